/*
 * stm32_tim.h - the three timer roles of a joint board, on timers that are register-identical on
 * the F205 and the F446 (general-purpose TIM2..TIM5: F4 RM0390 18 / F2 RM0033 14; basic
 * TIM6/TIM7: F4 20 / F2 16):
 *   - periodic update interrupt (control loop), basic timer;
 *   - quadrature encoder interface (motor encoder), 32-bit general-purpose timer;
 *   - PWM output on channel 1 (torque reference to the motor drive).
 */
#ifndef STM32_TIM_H
#define STM32_TIM_H

#include <stdint.h>
#include "stm32_regs.h"

/* Update interrupt every psc * (arr + 1) timer clocks; counter stopped until stm32_tim_start. */
void stm32_tim_periodic_init(stm32_tim_t *t, uint32_t psc, uint32_t arr);

/* Encoder mode 3 (x4, F4 18.3.16 / F2 14.3.16) on TI1/TI2, free-running over the full counter
 * range (ARR = 0xFFFFFFFF on the 32-bit TIM2/TIM5), digital input filter `filter` (ICxF code,
 * 0..15), counter cleared and started. */
void stm32_tim_encoder_init(stm32_tim_t *t, uint32_t filter);

/* Edge-aligned PWM mode 1 on channel 1 with preloaded ARR/CCR1, started with CCR1 = ccr. */
void stm32_tim_pwm_init(stm32_tim_t *t, uint32_t psc, uint32_t arr, uint32_t ccr);

static inline void stm32_tim_start(stm32_tim_t *t) { t->CR1 |= TIM_CR1_CEN; }
static inline void stm32_tim_stop(stm32_tim_t *t) { t->CR1 &= ~TIM_CR1_CEN; }
static inline void stm32_tim_pwm_set(stm32_tim_t *t, uint32_t ccr) { t->CCR1 = ccr; }
static inline int32_t stm32_tim_count(const stm32_tim_t *t) { return (int32_t)t->CNT; }

/* Acknowledges the update flag (SR is rc_w0: writing 0 clears, 1 leaves other flags alone).
 * Returns whether it was set. */
static inline int stm32_tim_ack_update(stm32_tim_t *t)
{
    int was = (t->SR & TIM_SR_UIF) != 0u;
    t->SR = ~TIM_SR_UIF;
    return was;
}
static inline int stm32_tim_update_pending(const stm32_tim_t *t)
{
    return (t->SR & TIM_SR_UIF) != 0u;
}

#endif /* STM32_TIM_H */
