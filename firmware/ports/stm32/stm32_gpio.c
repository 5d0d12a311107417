/* stm32_gpio.c - see stm32_gpio.h. Register layout: F4 RM0390 7.4 / F2 RM0033 6.4. */
#include "stm32_gpio.h"

static void set2(volatile uint32_t *reg, uint32_t pin, uint32_t v)
{
    *reg = (*reg & ~(3u << (2u * pin))) | ((v & 3u) << (2u * pin));
}

void stm32_gpio_af(stm32_gpio_t *port, uint32_t pin, uint32_t af, stm32_pull pull,
                   stm32_speed speed)
{
    volatile uint32_t *afr = &port->AFR[pin >> 3];
    uint32_t shift = 4u * (pin & 7u);
    *afr = (*afr & ~(0xFu << shift)) | ((af & 0xFu) << shift);
    port->OTYPER &= ~(1u << pin);
    set2(&port->OSPEEDR, pin, (uint32_t)speed);
    set2(&port->PUPDR, pin, (uint32_t)pull);
    set2(&port->MODER, pin, 2u); /* alternate function, configured last */
}

void stm32_gpio_output(stm32_gpio_t *port, uint32_t pin, uint32_t level, stm32_speed speed)
{
    stm32_gpio_write(port, pin, level);
    port->OTYPER &= ~(1u << pin);
    set2(&port->OSPEEDR, pin, (uint32_t)speed);
    set2(&port->PUPDR, pin, (uint32_t)STM32_PULL_NONE);
    set2(&port->MODER, pin, 1u);
}
