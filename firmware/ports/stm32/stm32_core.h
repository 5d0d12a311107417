/*
 * stm32_core.h - Cortex-M3/M4 core helpers (interrupt masking, NVIC, barriers, reset) written
 * against the ARMv7-M architecture and PM0214 / PM0056. Header-only, static inline.
 */
#ifndef STM32_CORE_H
#define STM32_CORE_H

#include <stdint.h>
#include "stm32_regs.h"

static inline void stm32_irq_disable_all(void) { __asm__ volatile("cpsid i" ::: "memory"); }
static inline void stm32_irq_enable_all(void) { __asm__ volatile("cpsie i" ::: "memory"); }
static inline void stm32_dsb(void) { __asm__ volatile("dsb" ::: "memory"); }
static inline void stm32_isb(void) { __asm__ volatile("isb" ::: "memory"); }

static inline uint32_t stm32_get_msp(void)
{
    uint32_t v;
    __asm__ volatile("mrs %0, msp" : "=r"(v));
    return v;
}

/* IPSR: number of the active exception (0 = thread mode). */
static inline uint32_t stm32_get_ipsr(void)
{
    uint32_t v;
    __asm__ volatile("mrs %0, ipsr" : "=r"(v));
    return v;
}

/* NVIC priority: 0 = most urgent; the STM32 keeps the top STM32_NVIC_PRIO_BITS bits. */
static inline void stm32_nvic_set_priority(uint32_t irq, uint32_t prio)
{
    STM32_NVIC_IPR[irq] = (uint8_t)((prio << (8u - STM32_NVIC_PRIO_BITS)) & 0xFFu);
}

static inline void stm32_nvic_enable(uint32_t irq)
{
    STM32_NVIC_ICPR[irq >> 5] = 1u << (irq & 31u);
    STM32_NVIC_ISER[irq >> 5] = 1u << (irq & 31u);
}

/* AIRCR.SYSRESETREQ (PM0214 4.4.4): request a system reset; never returns. */
__attribute__((noreturn)) static inline void stm32_system_reset(void)
{
    stm32_dsb();
    STM32_SCB->AIRCR = SCB_AIRCR_VECTKEY | SCB_AIRCR_SYSRESETREQ;
    stm32_dsb();
    for (;;) {
        /* the reset takes a few cycles to assert */
    }
}

#endif /* STM32_CORE_H */
