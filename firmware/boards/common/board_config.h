/*
 * board_config.h - values derived from a board's board.h, the build-time knobs of the joint
 * image, and compile-time checks that hold every derived number to the part's limits.
 * Integer arithmetic only (the fixed-point image contains no float, not even at start-up).
 *
 * Build-time knobs (boards.mk passes them; defaults below):
 *   JOINT_CONTROL_HZ    control-loop rate, TIM7 update interrupt          (default 5000)
 *   JOINT_PWM_HZ        torque-reference PWM frequency                    (default 20000)
 *   JOINT_CAN_NODE_ID   protocol node id of this board (1..4)             (default 1)
 */
#ifndef BOARD_CONFIG_H
#define BOARD_CONFIG_H

#include "board.h"

#ifndef JOINT_CONTROL_HZ
#define JOINT_CONTROL_HZ 5000u
#endif
#ifndef JOINT_PWM_HZ
#define JOINT_PWM_HZ 20000u
#endif
#ifndef JOINT_CAN_NODE_ID
#define JOINT_CAN_NODE_ID 1u
#endif

/* ---- Clock tree ----------------------------------------------------------------------- */
#define BOARD_VCO_IN_HZ (BOARD_HSE_HZ / BOARD_PLLM)
#define BOARD_VCO_OUT_HZ (BOARD_VCO_IN_HZ * BOARD_PLLN)
#define BOARD_SYSCLK_HZ (BOARD_VCO_OUT_HZ / BOARD_PLLP)
#define BOARD_HCLK_HZ (BOARD_SYSCLK_HZ / BOARD_AHB_DIV)
#define BOARD_APB1_HZ (BOARD_HCLK_HZ / BOARD_APB1_DIV)
#define BOARD_APB2_HZ (BOARD_HCLK_HZ / BOARD_APB2_DIV)
/* Timers on an APB bus run at 2x the bus clock when its prescaler is not 1 (F4 6.2 / F2 5.2). */
#define BOARD_APB1_TIMER_HZ (BOARD_APB1_DIV == 1u ? BOARD_APB1_HZ : 2u * BOARD_APB1_HZ)
#define BOARD_APB2_TIMER_HZ (BOARD_APB2_DIV == 1u ? BOARD_APB2_HZ : 2u * BOARD_APB2_HZ)

_Static_assert(BOARD_HSE_HZ % BOARD_PLLM == 0u, "VCO input must be an integer frequency");
_Static_assert(BOARD_VCO_IN_HZ >= BOARD_VCO_IN_MIN_HZ && BOARD_VCO_IN_HZ <= BOARD_VCO_IN_MAX_HZ,
               "PLL VCO input out of range");
_Static_assert(BOARD_VCO_OUT_HZ >= BOARD_VCO_OUT_MIN_HZ &&
                   BOARD_VCO_OUT_HZ <= BOARD_VCO_OUT_MAX_HZ,
               "PLL VCO output out of range");
_Static_assert(BOARD_PLLP == 2u || BOARD_PLLP == 4u || BOARD_PLLP == 6u || BOARD_PLLP == 8u,
               "PLLP must be 2, 4, 6 or 8");
_Static_assert(BOARD_PLLQ >= 2u && BOARD_PLLQ <= 15u, "PLLQ must be 2..15");
_Static_assert(BOARD_PLLM >= 2u && BOARD_PLLM <= 63u, "PLLM must be 2..63");
_Static_assert(BOARD_VCO_OUT_HZ / BOARD_PLLQ <= 48000000u, "48 MHz domain above 48 MHz");
_Static_assert(BOARD_SYSCLK_HZ <= BOARD_SYSCLK_MAX_HZ, "SYSCLK above the part's maximum");
_Static_assert(BOARD_APB1_HZ <= BOARD_APB1_MAX_HZ, "APB1 above the part's maximum");
_Static_assert(BOARD_APB2_HZ <= BOARD_APB2_MAX_HZ, "APB2 above the part's maximum");
_Static_assert(BOARD_FLASH_LATENCY ==
                   (BOARD_HCLK_HZ + BOARD_HCLK_PER_WS_HZ - 1u) / BOARD_HCLK_PER_WS_HZ - 1u,
               "flash wait states do not match HCLK (2.7-3.6 V table)");

/* ---- Control loop: TIM7 (basic timer, APB1 timer clock) ------------------------------- */
#define JOINT_CTRL_TICKS (BOARD_APB1_TIMER_HZ / JOINT_CONTROL_HZ)
#define JOINT_CTRL_PSC ((JOINT_CTRL_TICKS + 65535u) / 65536u) /* smallest prescaler that fits */
#define JOINT_CTRL_ARR (JOINT_CTRL_TICKS / JOINT_CTRL_PSC - 1u)
#define JOINT_CONTROL_PERIOD_NS \
    ((uint32_t)((1000000000ull * JOINT_CTRL_PSC * (JOINT_CTRL_ARR + 1u)) / BOARD_APB1_TIMER_HZ))
_Static_assert(JOINT_CONTROL_HZ >= 100u && JOINT_CONTROL_HZ <= 20000u,
               "control rate outside 100 Hz .. 20 kHz");
_Static_assert(BOARD_APB1_TIMER_HZ % JOINT_CONTROL_HZ == 0u,
               "control rate must divide the APB1 timer clock exactly");
/* With PSC = 1 (some clock trees) this is trivially true; it matters for the others. */
// cppcheck-suppress moduloofone
_Static_assert(JOINT_CTRL_TICKS % JOINT_CTRL_PSC == 0u, "control period not exact with this PSC");
_Static_assert(JOINT_CTRL_ARR <= 0xFFFFu, "TIM7 is a 16-bit timer");

/* ---- Torque reference PWM: TIM4 CH1 (APB1 timer clock) -------------------------------- */
/* Convention of the drive's torque input: duty 50 % = zero torque, 10 % = -tau_max,
 * 90 % = +tau_max; 0 % (line held low) = no valid command (outputs off). */
#define JOINT_PWM_PERIOD (BOARD_APB1_TIMER_HZ / JOINT_PWM_HZ)
#define JOINT_PWM_ARR (JOINT_PWM_PERIOD - 1u)
#define JOINT_PWM_MID (JOINT_PWM_PERIOD / 2u)
#define JOINT_PWM_SPAN ((JOINT_PWM_PERIOD * 4u) / 10u) /* 40 % of the period = full torque */
#define JOINT_PWM_OFF 0u
_Static_assert(BOARD_APB1_TIMER_HZ % JOINT_PWM_HZ == 0u, "PWM frequency must divide the clock");
_Static_assert(JOINT_PWM_ARR <= 0xFFFFu, "TIM4 is a 16-bit timer");
_Static_assert(JOINT_PWM_PERIOD >= 1000u, "PWM resolution below 10 bits");

/* ---- CAN: classic CAN at 1 Mbit/s from the APB1 clock ---------------------------------
 * 15 time quanta per bit: SYNC_SEG 1 + BS1 12 + BS2 2, SJW 1; sample point (1+12)/15 = 86.7 %
 * (CiA 301 recommends 87.5 % at 1 Mbit/s; 86.7 % is the nearest with 15 tq).
 *   F446: APB1 45 MHz, BRP 3 -> tq 66.7 ns;  F205: APB1 30 MHz, BRP 2 -> tq 66.7 ns.
 * BTR codes are value - 1: F446 0x001B0002, F205 0x001B0001. */
#define JOINT_CAN_BITRATE 1000000u
#define JOINT_CAN_TQ_PER_BIT 15u
#define JOINT_CAN_TS1 12u
#define JOINT_CAN_TS2 2u
#define JOINT_CAN_SJW 1u
#define JOINT_CAN_BRP (BOARD_APB1_HZ / (JOINT_CAN_BITRATE * JOINT_CAN_TQ_PER_BIT))
_Static_assert(1u + JOINT_CAN_TS1 + JOINT_CAN_TS2 == JOINT_CAN_TQ_PER_BIT, "tq per bit");
_Static_assert(BOARD_APB1_HZ % (JOINT_CAN_BITRATE * JOINT_CAN_TQ_PER_BIT) == 0u,
               "APB1 clock does not give exactly 1 Mbit/s with 15 tq per bit");
_Static_assert(JOINT_CAN_BRP >= 1u && JOINT_CAN_BRP <= 1024u, "BRP out of range");
_Static_assert(JOINT_CAN_SJW <= JOINT_CAN_TS2, "SJW must not exceed TS2");

/* Placeholder identifier layout until the protocol issue defines one: a standard 11-bit ID
 * whose low 4 bits are the destination node (1..15), 0 = broadcast. Only these two filters
 * change when the protocol lands. */
/* Node ids of the protocol (firmware/protocol/wallbrace.dbc): 1, 2 right shoulder pitch and
 * elbow, 3, 4 left. The acceptance filters come from the application (wb_board_rx_ids). */
_Static_assert(JOINT_CAN_NODE_ID >= 1u && JOINT_CAN_NODE_ID <= 4u, "JOINT_CAN_NODE_ID: 1..4");

/* ---- Independent watchdog ------------------------------------------------------------- */
/* LSI 32 kHz nominal, /32 (PR = 3) -> 1 ms per count, reload 99 -> 100 ms nominal
 * (68..188 ms over the LSI spread of 17..47 kHz): > 300 control periods at 5 kHz. */
#define JOINT_IWDG_PR 3u
#define JOINT_IWDG_RELOAD 99u

/* ---- Bounded waits -------------------------------------------------------------------- */
/* SPI: one byte at SCK = APB2 / 2^(BR+1) lasts 8 * 2^(BR+1) APB2 clocks; a poll costs at least
 * one HCLK, so 4x the byte time in HCLK cycles is a budget the hardware can never legitimately
 * exceed. */
#define JOINT_SPI_POLLS (4u * 8u * (2u << BOARD_SPI_BR) * (BOARD_HCLK_HZ / BOARD_APB2_HZ))
/* CAN mode changes: entering init takes < 1 bit time, leaving it 11 recessive bits (11 us);
 * 100000 polls is > 500 us even at 180 MHz. */
#define JOINT_CAN_POLLS 100000u
/* IWDG prescaler/reload update: a few LSI periods (< 0.3 ms at the slowest 17 kHz LSI);
 * 200000 polls is > 1 ms even at 180 MHz. */
#define JOINT_IWDG_POLLS 200000u
/* Link encoder: consecutive failed reads tolerated before the board latches a fault. */
#define JOINT_ENC_MAX_MISSES 3u

#endif /* BOARD_CONFIG_H */
