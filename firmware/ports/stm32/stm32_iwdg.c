/* stm32_iwdg.c - see stm32_iwdg.h. Sequence: F4 RM0390 21.3.2 / F2 RM0033 17.3.2. */
#include "stm32_iwdg.h"

#include "stm32_wait.h"

int stm32_iwdg_start(uint32_t pr, uint32_t rl, uint32_t polls)
{
    /* Freeze the watchdog while a debugger halts the core (DBGMCU_APB1_FZ.DBG_IWDG_STOP). */
    STM32_DBGMCU->APB1_FZ |= DBGMCU_APB1_FZ_IWDG;
    STM32_IWDG->KR = IWDG_KEY_START;  /* starts the LSI and the counter */
    STM32_IWDG->KR = IWDG_KEY_ACCESS; /* unlock PR and RLR */
    STM32_IWDG->PR = pr & 7u;
    STM32_IWDG->RLR = rl & 0xFFFu;
    int ok = stm32_wait_flags(&STM32_IWDG->SR, IWDG_SR_PVU | IWDG_SR_RVU, 0u, polls);
    STM32_IWDG->KR = IWDG_KEY_RELOAD; /* load the new reload value, relock */
    return ok ? 0 : -1;
}
