/*
 * stm32_gpio.h - GPIO pin configuration (F4 RM0390 7.4 / F2 RM0033 6.4; identical on both).
 */
#ifndef STM32_GPIO_H
#define STM32_GPIO_H

#include <stdint.h>
#include "stm32_regs.h"

typedef enum { STM32_PULL_NONE = 0, STM32_PULL_UP = 1, STM32_PULL_DOWN = 2 } stm32_pull;
/* OSPEEDR codes: 0 low, 1 medium, 2 fast, 3 high (F4 7.4.3). */
typedef enum { STM32_SPEED_LOW = 0, STM32_SPEED_MEDIUM = 1, STM32_SPEED_FAST = 2 } stm32_speed;

/* Alternate function `af` (0..15, datasheet "Alternate function mapping" table), push-pull. */
void stm32_gpio_af(stm32_gpio_t *port, uint32_t pin, uint32_t af, stm32_pull pull,
                   stm32_speed speed);
/* Push-pull output driven to `level` before the pin switches to output (no glitch). */
void stm32_gpio_output(stm32_gpio_t *port, uint32_t pin, uint32_t level, stm32_speed speed);

static inline void stm32_gpio_write(stm32_gpio_t *port, uint32_t pin, uint32_t level)
{
    port->BSRR = level ? (1u << pin) : (1u << (pin + 16u)); /* atomic set/reset (F4 7.4.7) */
}

#endif /* STM32_GPIO_H */
