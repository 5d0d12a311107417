/*
 * stm32_rcc.h - clock tree start-up for the STM32F2/F4: HSE crystal -> main PLL -> SYSCLK, flash
 * wait states, AHB/APB prescalers (F4 6.2-6.3 / F2 5.2-5.3). Integer-only.
 */
#ifndef STM32_RCC_H
#define STM32_RCC_H

#include <stdint.h>

/* Peripheral clock enable with a read-back: the STM32F4 errata sheets ("delay after an RCC
 * peripheral clock enabling", e.g. ES0298 for the F446) require a delay before the first access
 * to the peripheral and list a read of the enable register as the workaround; it is harmless on
 * the F205 and used there too. */
static inline void stm32_rcc_enable(volatile uint32_t *enr, uint32_t bits)
{
    *enr |= bits;
    (void)*enr;
}

typedef struct {
    uint32_t pllm;         /* VCO input = HSE / pllm (1..2 MHz) */
    uint32_t plln;         /* VCO output = VCO input * plln */
    uint32_t pllp;         /* SYSCLK = VCO / pllp, pllp in {2, 4, 6, 8} */
    uint32_t pllq;         /* 48 MHz domain = VCO / pllq, 2..15 */
    uint32_t pllr;         /* F446 only: VCO / pllr (2..7); 0 on parts without PLLR */
    uint32_t ppre1;        /* RCC_PPRE_DIVx code for APB1 */
    uint32_t ppre2;        /* RCC_PPRE_DIVx code for APB2 */
    uint32_t flash_latency;/* wait states for HCLK at 2.7..3.6 V */
    uint8_t overdrive;     /* F446: VOS scale 1 + over-drive (needed above 168 MHz) */
} stm32_clock_config;

typedef enum {
    STM32_CLOCK_OK = 0,
    STM32_CLOCK_ERR_HSE = 1,       /* crystal did not start */
    STM32_CLOCK_ERR_PLL = 2,       /* PLL did not lock */
    STM32_CLOCK_ERR_OVERDRIVE = 3, /* over-drive not ready */
    STM32_CLOCK_ERR_FLASH = 4,     /* latency did not read back */
    STM32_CLOCK_ERR_SWITCH = 5     /* SYSCLK did not switch to the PLL */
} stm32_clock_status;

/* Starts HSE, the PLL and switches SYSCLK, every wait bounded by STM32_CLOCK_TIMEOUT polls.
 * On failure the part stays on the 16 MHz HSI (the reset clock) and the error is returned.
 * Enables the clock security system (an HSE failure later raises the NMI). */
stm32_clock_status stm32_clock_init(const stm32_clock_config *c);

/* Bounded polls per hardware flag during clock start-up. HSE start-up is specified at 2 ms
 * typical (datasheet tSU(HSE)); at 16 MHz HSI one poll is >= 4 cycles, so 200000 polls cover
 * >= 50 ms. */
#define STM32_CLOCK_TIMEOUT 200000u

#endif /* STM32_RCC_H */
