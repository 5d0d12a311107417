/*
 * wb_codec_real.h - conversions between raw CAN field values (scale 2^exp2) and the control
 * core's ajc_real, for the board application. Exact for the fixed backend (a shift) and the
 * float backend (a power-of-two multiply). Encoding rounds to nearest and saturates.
 */
#ifndef WB_CODEC_REAL_H
#define WB_CODEC_REAL_H

#include "ajc_real.h"
#include "wb_codec.h"

#if defined(AJC_BACKEND_FIXED)
static inline ajc_real wb_real_from_raw(int32_t raw, int8_t exp2)
{
    int sh = AJC_FRAC_BITS + exp2;
    if (sh >= 0) {
        return ajc_sat64((int64_t)raw * ((int64_t)1 << sh));
    }
    return (ajc_real)((raw + (1 << (-sh - 1))) >> -sh);
}
static inline int64_t wb_raw_from_real(ajc_real x, int8_t exp2)
{
    int sh = AJC_FRAC_BITS + exp2;
    if (sh <= 0) {
        return (int64_t)x * ((int64_t)1 << -sh);
    }
    return ((int64_t)x + (1LL << (sh - 1))) >> sh;
}
#else
static inline float wb_pow2f(int8_t e)
{
    float s = 1.0f;
    for (int8_t i = 0; i < e && i < 64; i++) {
        s *= 2.0f;
    }
    for (int8_t i = 0; i > e && i > -64; i--) {
        s *= 0.5f;
    }
    return s;
}
static inline ajc_real wb_real_from_raw(int32_t raw, int8_t exp2)
{
    return (float)raw * wb_pow2f(exp2);
}
static inline int64_t wb_raw_from_real(ajc_real x, int8_t exp2)
{
    float v = x * wb_pow2f((int8_t)-exp2);
    if (!(v == v)) {
        return 0; /* NaN: callers never pass one; keep it harmless */
    }
    if (v > 2.0e9f) {
        return 2000000000LL;
    }
    if (v < -2.0e9f) {
        return -2000000000LL;
    }
    return (int64_t)(v >= 0.0f ? v + 0.5f : v - 0.5f);
}
#endif

/* Signal value of a decoded frame as ajc_real. */
static inline ajc_real wb_sig_real(const wb_frame_desc *fd, const int32_t raw[], unsigned sig)
{
    return wb_real_from_raw(raw[sig], fd->sigs[sig].exp2);
}

#endif
