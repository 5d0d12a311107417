/*
 * stm32_abs_encoder.h - link-side absolute encoder read over SPI (SSI-style single-turn encoder,
 * 18 bits per revolution).
 *
 * Frame assumed (24 clocks, MSB first, as RLS Orbis/AksIM-class SPI encoders send it; check the
 * real part's datasheet before use and adapt ABS_ENC_* below):
 *   bits 23..6  position, 18 bits, 0 .. 2^18 - 1 per link revolution
 *   bit  5      nE  error,   active low  (0 = position invalid)
 *   bit  4      nW  warning, active low  (counted, position still used)
 *   bits 3..0   ignored
 * A frame of all ones (MISO pulled up, encoder absent) or with nE = 0 is rejected.
 */
#ifndef STM32_ABS_ENCODER_H
#define STM32_ABS_ENCODER_H

#include <stdint.h>
#include "stm32_regs.h"

#define ABS_ENC_BITS 18u
#define ABS_ENC_COUNTS (1u << ABS_ENC_BITS)
#define ABS_ENC_FRAME_BYTES 3u
#define ABS_ENC_POS_SHIFT 6u
#define ABS_ENC_NERR (1u << 5)
#define ABS_ENC_NWARN (1u << 4)

typedef enum {
    ABS_ENC_OK = 0,
    ABS_ENC_WARN = 1,      /* position valid, warning bit set */
    ABS_ENC_TIMEOUT = -1,  /* SPI flag wait ran out of its budget */
    ABS_ENC_BUS = -2,      /* overrun or mode fault */
    ABS_ENC_INVALID = -3   /* error bit or all-ones frame */
} abs_enc_status;

typedef struct {
    stm32_spi_t *spi;
    stm32_gpio_t *cs_port;
    uint32_t cs_pin;
    uint32_t polls; /* poll budget per SPI flag */
} abs_encoder;

/* Decodes one 24-bit frame (pure; also used by tests). */
abs_enc_status abs_encoder_decode(uint32_t frame, uint32_t *position);

/* One bounded read: CS low, 3 bytes, CS high. *position is written only on success. */
abs_enc_status abs_encoder_read(const abs_encoder *e, uint32_t *position);

#endif /* STM32_ABS_ENCODER_H */
