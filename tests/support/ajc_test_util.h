/* ajc_test_util.h - conversions between ajc_real and double for the tests (never in firmware). */
#ifndef AJC_TEST_UTIL_H
#define AJC_TEST_UTIL_H

#include <math.h>
#include "ajc_real.h"

#if defined(AJC_BACKEND_FIXED)
static inline double r2d(ajc_real x) { return (double)x / 65536.0; }
static inline ajc_real d2r(double x)
{
    double v = floor(x * 65536.0 + 0.5);
    if (v > 2147483647.0) {
        v = 2147483647.0;
    }
    if (v < -2147483647.0) {
        v = -2147483647.0;
    }
    return (ajc_real)v;
}
/* one LSB of the backend, as a double */
#define AJC_LSB (1.0 / 65536.0)
#else
static inline double r2d(ajc_real x) { return (double)x; }
static inline ajc_real d2r(double x) { return (float)x; }
#define AJC_LSB 1.0e-7
#endif

#endif
