/*
 * board.h - STM32F446RE joint board (Cortex-M4F, 180 MHz; float backend image).
 * Everything board-specific that the shared code (firmware/ports/stm32, boards/common) needs.
 * Sources: RM0390 (reference manual), DS10693 (STM32F446xC/E datasheet).
 */
#ifndef BOARD_H
#define BOARD_H

#include "stm32_regs.h"

#define BOARD_NAME "stm32f446re"
#define BOARD_DEVID 0x421u      /* DBGMCU_IDCODE.DEV_ID (RM0390 33.6.1) */
#define BOARD_CPU_PARTNO 0xC24u /* Cortex-M4 */
#define BOARD_HAS_FPU 1
#define BOARD_IRQ_COUNT 97u     /* external interrupts 0..96 (RM0390 10.2, vector table) */

/* Memory (RM0390 2.2.2, 3.3): 512 KiB flash, 128 KiB SRAM (SRAM1 112 KiB + SRAM2 16 KiB,
 * contiguous). The linker script carries the same numbers. */
#define BOARD_FLASH_SIZE (512u * 1024u)
#define BOARD_SRAM_SIZE (128u * 1024u)

/* Clock tree (RM0390 6.2, clock tree figure): HSE 8 MHz crystal -> /M=4 -> 2 MHz VCO input
 * -> xN=180 -> 360 MHz VCO -> /P=2 -> SYSCLK 180 MHz (VOS scale 1 + over-drive, RM0390 5.1.4).
 * /Q=8 -> 45 MHz (48 MHz domain unused: no USB/SDIO), /R=2 -> 180 MHz (unused).
 * AHB /1 = 180 MHz, APB1 /4 = 45 MHz (max 45), APB2 /2 = 90 MHz (max 90).
 * Timer clocks are 2x their APB clock when the APB prescaler is not 1 (RCC_DCKCFGR.TIMPRE = 0):
 * APB1 timers (TIM2, TIM4, TIM7) 90 MHz, APB2 timers 180 MHz.
 * Flash: 5 wait states for 150 < HCLK <= 180 MHz at 2.7-3.6 V (RM0390 3.4.1, "number of wait
 * states according to CPU clock (HCLK) frequency"). */
#define BOARD_HSE_HZ 8000000u
#define BOARD_PLLM 4u
#define BOARD_PLLN 180u
#define BOARD_PLLP 2u
#define BOARD_PLLQ 8u
#define BOARD_PLLR 2u
#define BOARD_AHB_DIV 1u
#define BOARD_APB1_DIV 4u
#define BOARD_APB2_DIV 2u
#define BOARD_PPRE1 RCC_PPRE_DIV4
#define BOARD_PPRE2 RCC_PPRE_DIV2
#define BOARD_FLASH_LATENCY 5u
#define BOARD_OVERDRIVE 1u
/* Part limits the compile-time checks hold the numbers above to (DS10693 6.3). */
#define BOARD_VCO_IN_MIN_HZ 950000u
#define BOARD_VCO_IN_MAX_HZ 2100000u
#define BOARD_VCO_OUT_MIN_HZ 100000000u
#define BOARD_VCO_OUT_MAX_HZ 432000000u
#define BOARD_SYSCLK_MAX_HZ 180000000u
#define BOARD_APB1_MAX_HZ 45000000u
#define BOARD_APB2_MAX_HZ 90000000u
#define BOARD_HCLK_PER_WS_HZ 30000000u /* one wait state per 30 MHz at 2.7-3.6 V */

/* Link encoder SPI1 on APB2 (90 MHz): BR = 4 -> /32 = 2.8125 MHz SCK. */
#define BOARD_SPI_BR 4u

/* ---- Pinout (LQFP64; the STM32F205RB board uses the same pins and AF numbers) -------------
 *   PA0  TIM2_CH1  AF1   motor encoder A      PA1  TIM2_CH2  AF1   motor encoder B
 *   PA4  GPIO out        link encoder CS (active low, idle high)
 *   PA5  SPI1_SCK  AF5   link encoder clock   PA6  SPI1_MISO AF5   link encoder data
 *   PB6  TIM4_CH1  AF2   torque reference PWM to the motor drive (20 kHz)
 *   PB12 GPIO out        DRV_EN, drive enable, active high (external pull-down)
 *   PB8  CAN1_RX   AF9   CAN transceiver RXD  PB9  CAN1_TX   AF9   CAN transceiver TXD
 *   PH0/PH1              8 MHz crystal (OSC_IN/OSC_OUT)
 *   PA13/PA14            SWDIO/SWCLK (reset default, left alone)
 * (DS10693 "Alternate function" table; same AF numbers in DS6329 for the F205.) */
#include "board_pins.h"

#endif /* BOARD_H */
