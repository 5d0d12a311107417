/* stm32_fault.c - see stm32_fault.h. */
#include "stm32_fault.h"

#include "stm32_core.h"
#include "stm32_regs.h"

__attribute__((section(".noinit"))) stm32_fault_record g_fault_record;

/* RAM bounds from the linker script: a stacked frame is read only if it lies inside. */
extern uint32_t _sram[];
extern uint32_t _eram[];

void stm32_fault_note(stm32_fault_reason reason, uint32_t detail)
{
    stm32_fault_record *r = &g_fault_record;
    if (r->magic != STM32_FAULT_MAGIC) {
        *r = (stm32_fault_record){0};
        r->magic = STM32_FAULT_MAGIC;
    }
    r->count++;
    r->reason = (uint32_t)reason;
    r->detail = detail;
}

void stm32_fault_entry(const uint32_t *frame, uint32_t exc_return)
{
    stm32_fault_safe_outputs();
    stm32_fault_note(FAULT_EXCEPTION, 0u);
    stm32_fault_record *r = &g_fault_record;
    r->exc = stm32_get_ipsr() & 0x1FFu;
    r->exc_return = exc_return;
    r->cfsr = STM32_SCB->CFSR;
    r->hfsr = STM32_SCB->HFSR;
    r->mmfar = STM32_SCB->MMFAR;
    r->bfar = STM32_SCB->BFAR;
    uintptr_t f = (uintptr_t)frame;
    if (f >= (uintptr_t)_sram && f + 32u <= (uintptr_t)_eram && (f & 3u) == 0u) {
        /* basic frame: r0 r1 r2 r3 r12 lr pc xpsr */
        r->lr = frame[5];
        r->pc = frame[6];
        r->xpsr = frame[7];
    } else {
        r->lr = r->pc = r->xpsr = 0u;
    }
    /* NMI from the clock security system: acknowledge CSSF or it would fire again at once. */
    if (r->exc == 2u) {
        STM32_RCC->CIR = RCC_CIR_CSSC;
    }
    stm32_system_reset();
}
