/*
 * stm32_stack.h - stack painting: Reset_Handler fills the free part of the stack region with
 * STM32_STACK_PAINT before main; stm32_stack_unused_bytes() counts how much of it was never
 * overwritten (the stack grows down from _estack toward _sstack). On a board this is the
 * measured counterpart of the static worst case that tools/fw_report.py computes.
 */
#ifndef STM32_STACK_H
#define STM32_STACK_H

#include <stdint.h>

#define STM32_STACK_PAINT 0x5AC3A55Cu

/* Bytes at the bottom of the stack region still holding the paint (bounded by the region). */
uint32_t stm32_stack_unused_bytes(void);

#endif /* STM32_STACK_H */
