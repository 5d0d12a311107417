/*
 * startup_mps2.c - reset and fault handling for the on-target test images (QEMU mps2-an385 /
 * mps2-an386). Output and exit status go through ARM semihosting (newlib rdimon): printf reaches
 * the host terminal and main's return value becomes QEMU's exit status.
 */
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

/* Linker-script symbols, as arrays: only their addresses mean something. */
extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start__[], __bss_end__[];
extern uint32_t __stack_top[];
extern void initialise_monitor_handles(void);
extern int main(void);
void Reset_Handler(void);
void Fault_Handler(void);
void _init(void);
void _fini(void);

/* newlib's exit path calls these; there are no static constructors to run in C. */
void _init(void) {}
void _fini(void) {}

void Fault_Handler(void)
{
    /* A fault in a test is a failure: leave QEMU with a distinct status. */
    _exit(99);
}

void Reset_Handler(void)
{
#if defined(__ARM_FP)
    /* Enable CP10/CP11 (the FPU) before any float instruction: CPACR at 0xE000ED88. */
    volatile uint32_t *cpacr = (volatile uint32_t *)0xE000ED88u;
    *cpacr |= 0xFu << 20;
    __asm volatile("dsb\n\tisb" ::: "memory");
#endif
    /* Sizes from the addresses as integers: the symbols are distinct objects to the compiler. */
    uintptr_t data_words = ((uintptr_t)__data_end - (uintptr_t)__data_start) / sizeof(uint32_t);
    uintptr_t bss_words = ((uintptr_t)__bss_end__ - (uintptr_t)__bss_start__) / sizeof(uint32_t);
    for (uintptr_t i = 0; i < data_words; i++) {
        __data_start[i] = __data_load[i];
    }
    for (uintptr_t i = 0; i < bss_words; i++) {
        __bss_start__[i] = 0;
    }
    initialise_monitor_handles();
    exit(main());
}

/* Vector table: initial stack pointer, reset, and the ARMv7-M system exceptions. */
__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))__stack_top,
    Reset_Handler,
    Fault_Handler, /* NMI */
    Fault_Handler, /* HardFault */
    Fault_Handler, /* MemManage */
    Fault_Handler, /* BusFault */
    Fault_Handler, /* UsageFault */
    0, 0, 0, 0,
    Fault_Handler, /* SVCall */
    Fault_Handler, /* DebugMonitor */
    0,
    Fault_Handler, /* PendSV */
    Fault_Handler, /* SysTick */
};
