/*
 * stm32_fault.h - what the firmware remembers about a fault, across the reset that follows it.
 *
 * The record lives in .noinit (not zeroed by Reset_Handler), so after a fault and the reset it
 * triggers the next boot can read what happened (the application layer will report it).
 * Sources: PM0214 / PM0056 4.4 (CFSR, HFSR, MMFAR, BFAR) and 2.3.7 (exception stack frame).
 */
#ifndef STM32_FAULT_H
#define STM32_FAULT_H

#include <stdint.h>

#define STM32_FAULT_MAGIC 0x46415554u /* "FAUT" */

/* Why the board is (or was) in its safe state. */
typedef enum {
    FAULT_NONE = 0,
    FAULT_EXCEPTION = 1,   /* hardware exception or unexpected interrupt (exc = number) */
    FAULT_CLOCK = 2,       /* HSE/PLL did not start (detail = stm32_clock_status) */
    FAULT_IMAGE = 3,       /* boot self check failed (detail = image_check_status) */
    FAULT_CPU = 4,         /* image built for another CPU (detail = CPUID) */
    FAULT_ENCODER = 5,     /* link encoder failed repeatedly (detail = last status) */
    FAULT_CORE_PARAMS = 6, /* ajc_joint_init rejected the board parameters (detail = status) */
    FAULT_PERIPHERAL = 7   /* a peripheral did not respond at bring-up (detail: 1 CAN, 2 IWDG) */
} stm32_fault_reason;

typedef struct {
    uint32_t magic;      /* STM32_FAULT_MAGIC when the record is valid */
    uint32_t count;      /* faults since the record was created (power-on) */
    uint32_t reason;     /* stm32_fault_reason */
    uint32_t detail;
    uint32_t exc;        /* IPSR exception number (2 NMI, 3 HardFault, 16+n IRQ n) */
    uint32_t exc_return; /* LR on exception entry */
    uint32_t pc, lr, xpsr; /* from the stacked frame, 0 if the frame was not in RAM */
    uint32_t cfsr, hfsr, mmfar, bfar;
} stm32_fault_record;

extern stm32_fault_record g_fault_record;

/* Records a fault (reason/detail) without resetting. */
void stm32_fault_note(stm32_fault_reason reason, uint32_t detail);

/* Called by the startup's Default_Handler with the active stack pointer (the hardware-stacked
 * frame) and EXC_RETURN: records everything, turns the outputs off and resets the MCU. */
__attribute__((noreturn)) void stm32_fault_entry(const uint32_t *frame, uint32_t exc_return);

/* Provided by the application (the board image): drive the actuator outputs to their safe
 * state. Must work from any context, touch only GPIO/timer registers, and return. */
void stm32_fault_safe_outputs(void);

#endif /* STM32_FAULT_H */
