/*
 * stm32_startup.c - the part of the reset and fault entry that every board shares (the boards'
 * start-up files keep only what differs: their vector tables and, on the M4F, the FPU enable).
 */
#include "stm32_startup.h"

#include "stm32_core.h"
#include "stm32_regs.h"
#include "stm32_stack.h"

/* Linker-script symbols (boards/common/joint_image.ld), as arrays: only their addresses count. */
extern uint32_t _sstack[];
extern uint32_t _sidata[];
extern uint32_t _sdata[];
extern uint32_t _edata[];
extern uint32_t _sbss[];
extern uint32_t _ebss[];

int main(void);

void stm32_startup_run(const void *vector_table)
{
    STM32_SCB->VTOR = (uint32_t)(uintptr_t)vector_table;

    /* .data initializers from flash, then .bss to zero (word loops bounded by the linker
     * symbols; volatile so the compiler does not replace them by library calls). Word counts
     * from the addresses as integers: the symbols are distinct objects to C. */
    uintptr_t data_words = ((uintptr_t)_edata - (uintptr_t)_sdata) / sizeof(uint32_t);
    uintptr_t bss_words = ((uintptr_t)_ebss - (uintptr_t)_sbss) / sizeof(uint32_t);
    volatile uint32_t *data = _sdata, *bss = _sbss;
    for (uintptr_t i = 0u; i < data_words; ++i) {
        data[i] = _sidata[i];
    }
    for (uintptr_t i = 0u; i < bss_words; ++i) {
        bss[i] = 0u;
    }

    /* Paint the stack region below the current frame (see stm32_stack.h). */
    uintptr_t sp = stm32_get_msp();
    for (volatile uint32_t *p = _sstack; (uintptr_t)p + 64u < sp; ++p) {
        *p = STM32_STACK_PAINT;
    }

    (void)main(); /* never returns */
    stm32_system_reset();
}
