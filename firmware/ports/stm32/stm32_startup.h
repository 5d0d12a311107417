/* stm32_startup.h - the reset path every board shares (stm32_startup.c). */
#ifndef STM32_STARTUP_H
#define STM32_STARTUP_H

#include <stdint.h>

/* Sets VTOR to the board's vector table, copies .data, zeroes .bss, paints the stack, runs
 * main(); resets the MCU if main ever returns. Called by the board's Reset_Handler. */
__attribute__((noreturn)) void stm32_startup_run(const void *vector_table);

#endif
