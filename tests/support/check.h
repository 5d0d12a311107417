/*
 * check.h - the assertion harness of the C unit tests.
 *
 * The same test sources run on the host (under ASan/UBSan, registered with ctest) and on the
 * target instruction set under QEMU with semihosting, where there is no cmocka or Criterion
 * library to link against (they need a hosted libc and are built for the host only). So this is
 * a deliberately tiny harness: each CHECK prints the failing expression with its numbers, and the
 * runner ends with the plain summary line "N passed, N failed" and a non-zero exit on failure.
 */
#ifndef CHECK_H
#define CHECK_H

#include <math.h>
#include <stdio.h>

extern int check_failures;   /* failed checks in the current test */
extern int check_total_fail; /* failed tests */
extern int check_total_pass; /* passed tests */

#define CHECK(cond)                                                                   \
    do {                                                                              \
        if (!(cond)) {                                                                \
            printf("  FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);                  \
            check_failures++;                                                         \
        }                                                                             \
    } while (0)

/* |got - want| <= tol, all as double; prints the numbers. */
#define CHECK_NEAR(got, want, tol)                                                    \
    do {                                                                              \
        double g_ = (double)(got), w_ = (double)(want), t_ = (double)(tol);           \
        if (!(fabs(g_ - w_) <= t_)) {                                                 \
            printf("  FAIL %s:%d: %s = %.9g, want %.9g +- %.3g\n", __FILE__, __LINE__, \
                   #got, g_, w_, t_);                                                 \
            check_failures++;                                                         \
        }                                                                             \
    } while (0)

#define CHECK_EQ_INT(got, want)                                                       \
    do {                                                                              \
        long long g_ = (long long)(got), w_ = (long long)(want);                      \
        if (g_ != w_) {                                                               \
            printf("  FAIL %s:%d: %s = %lld, want %lld\n", __FILE__, __LINE__, #got,   \
                   g_, w_);                                                           \
            check_failures++;                                                         \
        }                                                                             \
    } while (0)

typedef void (*check_fn)(void);

/* Runs one test function and records the result. */
void check_run(const char *name, check_fn fn);
/* Prints "N passed, N failed" and returns the process exit code (0 when all passed). */
int check_summary(const char *suite);

#define RUN(fn) check_run(#fn, fn)

#endif /* CHECK_H */
