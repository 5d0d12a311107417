/*
 * board_pins.h - the pin assignment of the joint board, the same on the STM32F446RE and the
 * STM32F205RB: both are LQFP64 "R" parts with the same alternate-function numbers on these pins
 * (DS10693 / DS6329 alternate-function tables). Each board.h documents the pinout and includes
 * this file after its register definitions.
 */
#ifndef BOARD_PINS_H
#define BOARD_PINS_H

#define BOARD_ENC_PORT STM32_GPIOA
#define BOARD_ENC_A_PIN 0u
#define BOARD_ENC_B_PIN 1u
#define BOARD_ENC_AF 1u
#define BOARD_SPI_CS_PORT STM32_GPIOA
#define BOARD_SPI_CS_PIN 4u
#define BOARD_SPI_PORT STM32_GPIOA
#define BOARD_SPI_SCK_PIN 5u
#define BOARD_SPI_MISO_PIN 6u
#define BOARD_SPI_AF 5u
#define BOARD_PWM_PORT STM32_GPIOB
#define BOARD_PWM_PIN 6u
#define BOARD_PWM_AF 2u
#define BOARD_DRV_EN_PORT STM32_GPIOB
#define BOARD_DRV_EN_PIN 12u
#define BOARD_DRV_EN_CLK RCC_AHB1ENR_GPIOBEN /* clock enable of the DRV_EN port */
#define BOARD_CAN_PORT STM32_GPIOB
#define BOARD_CAN_RX_PIN 8u
#define BOARD_CAN_TX_PIN 9u
#define BOARD_CAN_AF 9u

#endif /* BOARD_PINS_H */
