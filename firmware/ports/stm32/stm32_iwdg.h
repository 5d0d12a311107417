/*
 * stm32_iwdg.h - independent watchdog (F4 RM0390 21 / F2 RM0033 17), clocked by the ~32 kHz LSI.
 * Once started it cannot be stopped until reset. The timeout is nominal: the LSI spreads over
 * 17..47 kHz (datasheet fLSI), so the real timeout is 0.68x..1.9x the nominal one.
 */
#ifndef STM32_IWDG_H
#define STM32_IWDG_H

#include <stdint.h>
#include "stm32_regs.h"

/* Starts the watchdog with prescaler code pr (0..6: /4../256) and reload rl (0..4095): timeout
 * = 4 * 2^pr * (rl + 1) / fLSI. Returns 0, or -1 if the prescaler/reload update did not
 * complete within `polls` (the watchdog then runs with the reset values, ~0.5 s). */
int stm32_iwdg_start(uint32_t pr, uint32_t rl, uint32_t polls);

static inline void stm32_iwdg_feed(void) { STM32_IWDG->KR = IWDG_KEY_RELOAD; }

#endif /* STM32_IWDG_H */
