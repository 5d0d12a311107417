/* stm32_abs_encoder.c - see stm32_abs_encoder.h. */
#include "stm32_abs_encoder.h"

#include "stm32_gpio.h"
#include "stm32_spi.h"

abs_enc_status abs_encoder_decode(uint32_t frame, uint32_t *position)
{
    frame &= 0xFFFFFFu;
    if (frame == 0xFFFFFFu || (frame & ABS_ENC_NERR) == 0u) {
        return ABS_ENC_INVALID;
    }
    *position = (frame >> ABS_ENC_POS_SHIFT) & (ABS_ENC_COUNTS - 1u);
    return (frame & ABS_ENC_NWARN) == 0u ? ABS_ENC_WARN : ABS_ENC_OK;
}

abs_enc_status abs_encoder_read(const abs_encoder *e, uint32_t *position)
{
    uint8_t rx[ABS_ENC_FRAME_BYTES] = {0u, 0u, 0u};
    stm32_gpio_write(e->cs_port, e->cs_pin, 0u);
    int rc = stm32_spi_transfer(e->spi, 0, rx, ABS_ENC_FRAME_BYTES, e->polls);
    stm32_gpio_write(e->cs_port, e->cs_pin, 1u);
    if (rc == -1) {
        return ABS_ENC_TIMEOUT;
    }
    if (rc != 0) {
        return ABS_ENC_BUS;
    }
    uint32_t frame = ((uint32_t)rx[0] << 16) | ((uint32_t)rx[1] << 8) | rx[2];
    return abs_encoder_decode(frame, position);
}
