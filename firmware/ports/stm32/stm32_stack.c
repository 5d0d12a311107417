/* stm32_stack.c - see stm32_stack.h. */
#include "stm32_stack.h"

/* Stack region from the linker script (MEMORY region STACK). */
extern uint32_t _sstack[];
extern uint32_t _estack[];

uint32_t stm32_stack_unused_bytes(void)
{
    const volatile uint32_t *p = _sstack;
    uint32_t n = 0u;
    uint32_t words = (uint32_t)(((uintptr_t)_estack - (uintptr_t)_sstack) / sizeof(uint32_t));
    while (n < words && p[n] == STM32_STACK_PAINT) {
        n++;
    }
    return 4u * n;
}
