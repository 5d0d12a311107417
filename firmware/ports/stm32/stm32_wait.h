/*
 * stm32_wait.h - the one way this firmware waits on a hardware flag: a bounded poll.
 * Every wait in the drivers goes through stm32_wait_flags() with an explicit poll budget, so no
 * loop can hang on a peripheral that never answers (missing crystal, unplugged bus, dead SPI).
 */
#ifndef STM32_WAIT_H
#define STM32_WAIT_H

#include <stdint.h>

/* Polls *reg until (*reg & mask) == want, at most `polls` times. Returns 1 on success, 0 on
 * timeout. */
static inline int stm32_wait_flags(const volatile uint32_t *reg, uint32_t mask, uint32_t want,
                                   uint32_t polls)
{
    for (uint32_t i = 0; i < polls; ++i) {
        if ((*reg & mask) == want) {
            return 1;
        }
    }
    return (*reg & mask) == want;
}

#endif /* STM32_WAIT_H */
