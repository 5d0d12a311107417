/*
 * board.h - STM32F205RB joint board (Cortex-M3, 120 MHz; fixed-point backend image).
 * Everything board-specific that the shared code (firmware/ports/stm32, boards/common) needs.
 * Sources: RM0033 (reference manual), DS6329 (STM32F205xx/F207xx datasheet).
 * Integer constants only: this image must not contain a single floating-point operation.
 */
#ifndef BOARD_H
#define BOARD_H

#include "stm32_regs.h"

#define BOARD_NAME "stm32f205rb"
#define BOARD_DEVID 0x411u      /* DBGMCU_IDCODE.DEV_ID (RM0033 32.6.1) */
#define BOARD_CPU_PARTNO 0xC23u /* Cortex-M3 */
#define BOARD_HAS_FPU 0
#define BOARD_IRQ_COUNT 81u     /* external interrupts 0..80 (RM0033 9.1.2, vector table) */

/* Memory (RM0033 2.3, 2.3.5; DS6329 device summary): STM32F205RB = 128 KiB flash (sectors 0-3
 * 16 KiB, sector 4 64 KiB), 64 KiB SRAM at 0x20000000. */
#define BOARD_FLASH_SIZE (128u * 1024u)
#define BOARD_SRAM_SIZE (64u * 1024u)

/* Clock tree (RM0033 5.2, clock tree figure): HSE 8 MHz crystal -> /M=8 -> 1 MHz VCO input
 * -> xN=240 -> 240 MHz VCO -> /P=2 -> SYSCLK 120 MHz; /Q=5 -> 48 MHz (USB/SDIO/RNG domain).
 * VCO input 1 MHz and N = 240 keep inside RM0033's ranges (VCO input 1..2 MHz, VCO output
 * 192..432 MHz, 192 <= N <= 432); the F2 has no PLLR and no voltage scaling/over-drive.
 * AHB /1 = 120 MHz, APB1 /4 = 30 MHz (max 30), APB2 /2 = 60 MHz (max 60).
 * Timer clocks 2x APB (prescaler != 1): APB1 timers (TIM2, TIM4, TIM7) 60 MHz, APB2 120 MHz.
 * Flash: 3 wait states for 90 < HCLK <= 120 MHz at 2.7-3.6 V (RM0033 2.3.4, "number of wait
 * states according to CPU clock (HCLK) frequency"). */
#define BOARD_HSE_HZ 8000000u
#define BOARD_PLLM 8u
#define BOARD_PLLN 240u
#define BOARD_PLLP 2u
#define BOARD_PLLQ 5u
#define BOARD_PLLR 0u /* no PLLR on the F2 */
#define BOARD_AHB_DIV 1u
#define BOARD_APB1_DIV 4u
#define BOARD_APB2_DIV 2u
#define BOARD_PPRE1 RCC_PPRE_DIV4
#define BOARD_PPRE2 RCC_PPRE_DIV2
#define BOARD_FLASH_LATENCY 3u
#define BOARD_OVERDRIVE 0u
/* Part limits the compile-time checks hold the numbers above to (DS6329 5.3, RM0033 5.3.2). */
#define BOARD_VCO_IN_MIN_HZ 1000000u
#define BOARD_VCO_IN_MAX_HZ 2000000u
#define BOARD_VCO_OUT_MIN_HZ 192000000u
#define BOARD_VCO_OUT_MAX_HZ 432000000u
#define BOARD_SYSCLK_MAX_HZ 120000000u
#define BOARD_APB1_MAX_HZ 30000000u
#define BOARD_APB2_MAX_HZ 60000000u
#define BOARD_HCLK_PER_WS_HZ 30000000u /* one wait state per 30 MHz at 2.7-3.6 V */

/* Link encoder SPI1 on APB2 (60 MHz): BR = 3 -> /16 = 3.75 MHz SCK. */
#define BOARD_SPI_BR 3u

/* ---- Pinout (LQFP64; identical to the STM32F446RE board) ---------------------------------
 *   PA0  TIM2_CH1  AF1   motor encoder A      PA1  TIM2_CH2  AF1   motor encoder B
 *   PA4  GPIO out        link encoder CS (active low, idle high)
 *   PA5  SPI1_SCK  AF5   link encoder clock   PA6  SPI1_MISO AF5   link encoder data
 *   PB6  TIM4_CH1  AF2   torque reference PWM to the motor drive (20 kHz)
 *   PB12 GPIO out        DRV_EN, drive enable, active high (external pull-down)
 *   PB8  CAN1_RX   AF9   CAN transceiver RXD  PB9  CAN1_TX   AF9   CAN transceiver TXD
 *   PH0/PH1              8 MHz crystal (OSC_IN/OSC_OUT)
 *   PA13/PA14            SWDIO/SWCLK (reset default, left alone)
 * (DS6329 "Alternate function mapping" table.) */
#include "board_pins.h"

#endif /* BOARD_H */
