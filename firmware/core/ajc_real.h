/*
 * ajc_real.h - the numeric backend of the arm-joint control core.
 *
 * One source, two backends, chosen at build time:
 *   AJC_BACKEND_FIXED  ajc_real is a signed Q16.16 integer (int32_t); every operation saturates
 *                      instead of wrapping, products and quotients go through 64-bit integers.
 *                      The image built with it contains no floating-point instruction and no
 *                      soft-float call (checked by tools/fw_check_nofloat.py in the build).
 *   AJC_BACKEND_FLOAT  ajc_real is IEEE-754 single precision, for an MCU with an FPU (Cortex-M4F).
 *
 * Why Q16.16 for everything: the largest magnitudes in the loop are stiffnesses (< 2000 Nm/rad),
 * torques (< 250 Nm) and control rates (< 32 kHz), all well inside +-32767; the smallest are the
 * encoder-derived angles (link encoder 24 urad per count) and the IIR coefficients (> 0.01),
 * which Q16.16 resolves to 15.3e-6. Quantities that need more resolution than that (encoder scales)
 * are carried as separate integer multipliers, see ajc_joint.h.
 *
 * Code using this header writes equations with ajc_add/ajc_mul/... and constants with AJC_R(x).
 * AJC_R(x) is a constant expression: for the fixed backend the compiler folds it into an integer,
 * so no floating-point code is ever emitted for it. Never apply AJC_R to a run-time value.
 */
#ifndef AJC_REAL_H
#define AJC_REAL_H

#include <stdint.h>

#if defined(AJC_BACKEND_FIXED) == defined(AJC_BACKEND_FLOAT)
#error "define exactly one of AJC_BACKEND_FIXED or AJC_BACKEND_FLOAT"
#endif

#if defined(AJC_BACKEND_FIXED)

typedef int32_t ajc_real;

#define AJC_FRAC_BITS 16
#define AJC_ONE ((ajc_real)65536)
#define AJC_REAL_MAX ((ajc_real)INT32_MAX)
#define AJC_REAL_MIN ((ajc_real)(-INT32_MAX)) /* symmetric: -MIN is representable */
#define AJC_EPS ((ajc_real)1)
/* Round-to-nearest constant conversion, folded at compile time. */
#define AJC_R(x) ((ajc_real)((x) >= 0 ? (double)(x) * 65536.0 + 0.5 : (double)(x) * 65536.0 - 0.5))
#define AJC_BACKEND_NAME "fixed-q16.16"

static inline ajc_real ajc_sat64(int64_t v)
{
    if (v > (int64_t)AJC_REAL_MAX) {
        return AJC_REAL_MAX;
    }
    if (v < (int64_t)AJC_REAL_MIN) {
        return AJC_REAL_MIN;
    }
    return (ajc_real)v;
}
/* Sum and difference: the same results as ajc_sat64 of the 64-bit sum, in 32-bit arithmetic
 * with the overflow flag (a 32-bit add and a branch on the M3, instead of a 64-bit add and two
 * 64-bit compares: the control step does about twenty of them). An overflow can only go the
 * way of a's sign (a + b beyond INT32_MAX needs a > 0; a - b beyond it needs a >= 0), and the
 * one in-range result outside the symmetric range, INT32_MIN, becomes AJC_REAL_MIN.
 * tests/unit/test_core.c compares them with the 64-bit definition. */
static inline ajc_real ajc_add(ajc_real a, ajc_real b)
{
    int32_t r;
    if (__builtin_add_overflow(a, b, &r)) {
        return a > 0 ? AJC_REAL_MAX : AJC_REAL_MIN;
    }
    return r == INT32_MIN ? AJC_REAL_MIN : r;
}
static inline ajc_real ajc_sub(ajc_real a, ajc_real b)
{
    int32_t r;
    if (__builtin_sub_overflow(a, b, &r)) {
        return a >= 0 ? AJC_REAL_MAX : AJC_REAL_MIN;
    }
    return r == INT32_MIN ? AJC_REAL_MIN : r;
}
static inline ajc_real ajc_neg(ajc_real a) { return a == INT32_MIN ? AJC_REAL_MAX : -a; }
/* Product with round-half-up: (a*b + 2^15) >> 16, arithmetic shift on the 64-bit product. */
static inline ajc_real ajc_mul(ajc_real a, ajc_real b)
{
    int64_t p = (int64_t)a * (int64_t)b;
    return ajc_sat64((p + (1LL << (AJC_FRAC_BITS - 1))) >> AJC_FRAC_BITS);
}
/* Quotient a/b rounded to nearest; division by zero saturates toward the sign of a. */
static inline ajc_real ajc_div(ajc_real a, ajc_real b)
{
    if (b == 0) {
        return a >= 0 ? AJC_REAL_MAX : AJC_REAL_MIN;
    }
    int64_t n = (int64_t)a * AJC_ONE;
    int64_t half = (b > 0 ? b : -(int64_t)b) / 2;
    n += ((n >= 0) == (b > 0)) ? half : -half;
    return ajc_sat64(n / b);
}
/* a*b/c with a 64-bit intermediate, so a*b may exceed the Q16.16 range (used by eq. 17, 24). */
static inline ajc_real ajc_muldiv(ajc_real a, ajc_real b, ajc_real c)
{
    if (c == 0) {
        return ((a >= 0) == (b >= 0)) ? AJC_REAL_MAX : AJC_REAL_MIN;
    }
    int64_t n = (int64_t)a * (int64_t)b; /* Q32.32 */
    int64_t half = (c > 0 ? c : -(int64_t)c) / 2;
    n += ((n >= 0) == (c > 0)) ? half : -half;
    return ajc_sat64(n / c);
}
static inline ajc_real ajc_from_int(int32_t i) { return ajc_sat64((int64_t)i * AJC_ONE); }
/* Integers have no NaN. */
static inline int ajc_is_nan(ajc_real x)
{
    (void)x;
    return 0;
}
/* x * ns / 1e9: a rate times a period given in nanoseconds (ns <= 2^32 - 1). */
static inline ajc_real ajc_mul_ns(ajc_real x, uint32_t ns)
{
    int64_t p = (int64_t)x * (int64_t)ns; /* |x| < 2^31, ns < 2^32: fits int64 */
    int64_t h = p >= 0 ? 500000000LL : -500000000LL;
    return ajc_sat64((p + h) / 1000000000LL);
}

/* Counts-to-value gain with more resolution than ajc_real: value = counts * gain.
 * Fixed: gain is the value per count scaled by 2^40 (Q16.16 result with 24 extra fraction bits),
 * so an 18-bit link encoder (24 urad per count) keeps 7 significant digits. */
typedef int64_t ajc_cgain;
#define AJC_CGAIN_SHIFT 24
/* 2*pi * 2^40, rounded: one revolution in the gain's scale. */
#define AJC_TWO_PI_Q40 ((int64_t)6908435304715LL)
/* rad per count of an encoder with counts_per_rev counts per revolution (counts_per_rev > 0). */
static inline ajc_cgain ajc_cgain_per_rev(int32_t counts_per_rev)
{
    return AJC_TWO_PI_Q40 / (int64_t)counts_per_rev;
}
/* gain * num / den (num, den > 0), e.g. rad/count -> rad/s per count at a rate num/den Hz. */
static inline ajc_cgain ajc_cgain_scale(ajc_cgain g, uint32_t num, uint32_t den)
{
    /* Divide first and add the remainder's share, so that g * num never overflows int64
     * (g < 2^41 for any encoder of >= 4 counts per revolution, num <= 2^32). */
    int64_t q = g / (int64_t)den, r = g % (int64_t)den;
    return q * (int64_t)num + (r * (int64_t)num) / (int64_t)den;
}
static inline ajc_real ajc_cgain_apply(int32_t counts, ajc_cgain g)
{
    /* The caller keeps |counts * g| < 2^63: positions use g < 2^31 (any encoder of more than
     * 3217 counts per revolution), velocities bound the count difference (ajc_joint.c). */
    int64_t p = (int64_t)counts * g;
    return ajc_sat64((p + (1LL << (AJC_CGAIN_SHIFT - 1))) >> AJC_CGAIN_SHIFT);
}
/* a * ga - b * gb with one rounding instead of two (for the spring deflection th_m - q).
 * |a|, |b| <= INT32_MAX and ga, gb < 2^31 keep each product below 2^62, their difference
 * below 2^63. */
static inline ajc_real ajc_cgain_diff(int32_t a, ajc_cgain ga, int32_t b, ajc_cgain gb)
{
    int64_t p = (int64_t)a * ga - (int64_t)b * gb;
    return ajc_sat64((p + (1LL << (AJC_CGAIN_SHIFT - 1))) >> AJC_CGAIN_SHIFT);
}

#else /* AJC_BACKEND_FLOAT */

typedef float ajc_real;

#define AJC_ONE 1.0f
#define AJC_REAL_MAX 3.0e38f
#define AJC_REAL_MIN (-3.0e38f)
#define AJC_EPS 1.0e-6f
#define AJC_R(x) ((float)(x))
#define AJC_BACKEND_NAME "float32"

static inline ajc_real ajc_add(ajc_real a, ajc_real b) { return a + b; }
static inline ajc_real ajc_sub(ajc_real a, ajc_real b) { return a - b; }
static inline ajc_real ajc_neg(ajc_real a) { return -a; }
static inline ajc_real ajc_mul(ajc_real a, ajc_real b) { return a * b; }
static inline ajc_real ajc_div(ajc_real a, ajc_real b)
{
    if (b == 0.0f) {
        return a >= 0.0f ? AJC_REAL_MAX : AJC_REAL_MIN;
    }
    return a / b;
}
static inline ajc_real ajc_muldiv(ajc_real a, ajc_real b, ajc_real c)
{
    if (c == 0.0f) {
        return ((a >= 0.0f) == (b >= 0.0f)) ? AJC_REAL_MAX : AJC_REAL_MIN;
    }
    return a * b / c;
}
static inline ajc_real ajc_from_int(int32_t i) { return (float)i; }
static inline int ajc_is_nan(ajc_real x) { return x != x; }
static inline ajc_real ajc_mul_ns(ajc_real x, uint32_t ns) { return x * ((float)ns * 1.0e-9f); }

typedef float ajc_cgain;
static inline ajc_cgain ajc_cgain_per_rev(int32_t counts_per_rev)
{
    return 6.28318530717958647692f / (float)counts_per_rev;
}
static inline ajc_cgain ajc_cgain_scale(ajc_cgain g, uint32_t num, uint32_t den)
{
    return g * ((float)num / (float)den);
}
static inline ajc_real ajc_cgain_apply(int32_t counts, ajc_cgain g) { return (float)counts * g; }
static inline ajc_real ajc_cgain_diff(int32_t a, ajc_cgain ga, int32_t b, ajc_cgain gb)
{
    return (float)a * ga - (float)b * gb;
}

#endif

static inline ajc_real ajc_min(ajc_real a, ajc_real b) { return a < b ? a : b; }
static inline ajc_real ajc_max(ajc_real a, ajc_real b) { return a > b ? a : b; }
/* NaN-safe in the float backend: a NaN compares false and is mapped to lo. */
static inline ajc_real ajc_clamp(ajc_real x, ajc_real lo, ajc_real hi)
{
    return !(x >= lo) ? lo : (x > hi ? hi : x);
}

static inline ajc_real ajc_abs(ajc_real a) { return a < 0 ? ajc_neg(a) : a; }

#endif /* AJC_REAL_H */
