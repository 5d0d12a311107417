/* stm32_tim.c - see stm32_tim.h. Register map: F4 RM0390 18.4 / F2 RM0033 14.4. */
#include "stm32_tim.h"

void stm32_tim_periodic_init(stm32_tim_t *t, uint32_t psc, uint32_t arr)
{
    t->CR1 = TIM_CR1_URS | TIM_CR1_ARPE; /* only overflow raises UIF, ARR buffered */
    t->PSC = psc - 1u;
    t->ARR = arr;
    t->EGR = TIM_EGR_UG;   /* load PSC/ARR now (URS: this does not set UIF) */
    t->SR = 0u;
    t->DIER = TIM_DIER_UIE;
}

void stm32_tim_encoder_init(stm32_tim_t *t, uint32_t filter)
{
    t->CR1 = 0u;
    t->SMCR = TIM_SMCR_SMS_ENC3;
    t->CCMR1 = TIM_CCMR1_CC1S_TI1 | TIM_CCMR1_CC2S_TI2 | ((filter & 0xFu) << TIM_CCMR1_IC1F_POS) |
               ((filter & 0xFu) << TIM_CCMR1_IC2F_POS);
    t->CCER = 0u; /* both inputs non-inverted, rising edge polarity (CCxP = CCxNP = 0) */
    t->PSC = 0u;
    t->ARR = 0xFFFFFFFFu;
    t->EGR = TIM_EGR_UG;
    t->CNT = 0u;
    t->SR = 0u;
    t->CR1 = TIM_CR1_CEN;
}

void stm32_tim_pwm_init(stm32_tim_t *t, uint32_t psc, uint32_t arr, uint32_t ccr)
{
    t->CR1 = TIM_CR1_ARPE;
    t->PSC = psc - 1u;
    t->ARR = arr;
    t->CCR1 = ccr;
    t->CCMR1 = TIM_CCMR1_OC1M_PWM1 | TIM_CCMR1_OC1PE;
    t->CCER = TIM_CCER_CC1E; /* active high */
    t->EGR = TIM_EGR_UG;     /* transfer the preloads */
    t->SR = 0u;
    t->CR1 = TIM_CR1_ARPE | TIM_CR1_CEN;
}
