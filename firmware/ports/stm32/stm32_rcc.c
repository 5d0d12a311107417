/*
 * stm32_rcc.c - HSE + main PLL start-up shared by the F205 and the F446 (same RCC layout:
 * F4 RM0390 6.3 / F2 RM0033 5.3). The sequence follows F4 6.2 / F2 5.2 and, for the F446 at
 * 180 MHz, the over-drive entry sequence of RM0390 5.1.4.
 */
#include "stm32_rcc.h"

#include "stm32_regs.h"
#include "stm32_wait.h"

stm32_clock_status stm32_clock_init(const stm32_clock_config *c)
{
    stm32_rcc_t *rcc = STM32_RCC;

    /* 1. Crystal oscillator on (RCC_CR.HSEON), wait HSERDY. */
    rcc->CR |= RCC_CR_HSEON;
    if (!stm32_wait_flags(&rcc->CR, RCC_CR_HSERDY, RCC_CR_HSERDY, STM32_CLOCK_TIMEOUT)) {
        rcc->CR &= ~RCC_CR_HSEON;
        return STM32_CLOCK_ERR_HSE;
    }

    /* 2. F446: regulator scale 1 (PWR_CR.VOS = 11, RM0390 5.1.3); VOS is applied when the PLL
     *    turns on, so it is written while the PLL is still off. */
    if (c->overdrive) {
        stm32_rcc_enable(&rcc->APB1ENR, RCC_APB1ENR_PWREN);
        STM32_PWR->CR = (STM32_PWR->CR & ~PWR_CR_VOS_MASK) | (3u << PWR_CR_VOS_POS);
    }

    /* 3. PLL off while configuring; source HSE. PLLP field: (P/2) - 1. */
    rcc->CR &= ~RCC_CR_PLLON;
    if (!stm32_wait_flags(&rcc->CR, RCC_CR_PLLRDY, 0u, STM32_CLOCK_TIMEOUT)) {
        return STM32_CLOCK_ERR_PLL;
    }
    /* Read-modify-write: only the fields are ours. On the F205 bits 31:28 are reserved and
     * "must be kept at reset value" (0x2, RM0033 5.3.2); on the F446 they hold PLLR. */
    uint32_t owned = RCC_PLLCFGR_PLLM_MASK | RCC_PLLCFGR_PLLN_MASK | RCC_PLLCFGR_PLLP_MASK |
                     RCC_PLLCFGR_PLLSRC_HSE | RCC_PLLCFGR_PLLQ_MASK;
    uint32_t fields = (c->pllm << RCC_PLLCFGR_PLLM_POS) | (c->plln << RCC_PLLCFGR_PLLN_POS) |
                      (((c->pllp >> 1) - 1u) << RCC_PLLCFGR_PLLP_POS) | RCC_PLLCFGR_PLLSRC_HSE |
                      (c->pllq << RCC_PLLCFGR_PLLQ_POS);
    if (c->pllr != 0u) {
        owned |= RCC_PLLCFGR_PLLR_MASK;
        fields |= c->pllr << RCC_PLLCFGR_PLLR_POS;
    }
    rcc->PLLCFGR = (rcc->PLLCFGR & ~owned) | (fields & owned);

    /* 4. Bus prescalers before the switch: AHB /1, APB1 and APB2 per board (F4 6.3.3). */
    rcc->CFGR = (rcc->CFGR & ~((0xFu << RCC_CFGR_HPRE_POS) | (7u << RCC_CFGR_PPRE1_POS) |
                               (7u << RCC_CFGR_PPRE2_POS))) |
                (c->ppre1 << RCC_CFGR_PPRE1_POS) | (c->ppre2 << RCC_CFGR_PPRE2_POS);

    /* 5. PLL on, wait for lock. */
    rcc->CR |= RCC_CR_PLLON;
    if (!stm32_wait_flags(&rcc->CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY, STM32_CLOCK_TIMEOUT)) {
        return STM32_CLOCK_ERR_PLL;
    }

    /* 6. F446 over-drive (RM0390 5.1.4 steps 3-4): ODEN, wait ODRDY; ODSWEN, wait ODSWRDY. */
    if (c->overdrive) {
        STM32_PWR->CR |= PWR_CR_ODEN;
        if (!stm32_wait_flags(&STM32_PWR->CSR, PWR_CSR_ODRDY, PWR_CSR_ODRDY,
                              STM32_CLOCK_TIMEOUT)) {
            return STM32_CLOCK_ERR_OVERDRIVE;
        }
        STM32_PWR->CR |= PWR_CR_ODSWEN;
        if (!stm32_wait_flags(&STM32_PWR->CSR, PWR_CSR_ODSWRDY, PWR_CSR_ODSWRDY,
                              STM32_CLOCK_TIMEOUT)) {
            return STM32_CLOCK_ERR_OVERDRIVE;
        }
    }

    /* 7. Flash wait states before raising HCLK (F4 3.5.1 / F2 2.3.4), with prefetch and the
     *    ART instruction/data caches; read back as the RM requires. */
    STM32_FLASHIF->ACR = (c->flash_latency & FLASH_ACR_LATENCY_MASK) | FLASH_ACR_PRFTEN |
                         FLASH_ACR_ICEN | FLASH_ACR_DCEN;
    if (!stm32_wait_flags(&STM32_FLASHIF->ACR, FLASH_ACR_LATENCY_MASK,
                          c->flash_latency & FLASH_ACR_LATENCY_MASK, STM32_CLOCK_TIMEOUT)) {
        return STM32_CLOCK_ERR_FLASH;
    }

    /* 8. SYSCLK <- PLL, wait SWS. */
    rcc->CFGR = (rcc->CFGR & ~RCC_CFGR_SW_MASK) | RCC_CFGR_SW_PLL;
    if (!stm32_wait_flags(&rcc->CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL, STM32_CLOCK_TIMEOUT)) {
        return STM32_CLOCK_ERR_SWITCH;
    }

    /* 9. Clock security system: an HSE failure switches to HSI and raises the NMI. */
    rcc->CR |= RCC_CR_CSSON;
    return STM32_CLOCK_OK;
}
