// check.hpp - the assertion harness of the planner's C++ tests (header-only).
//
// Same output shape as tests/support/check.h (the C harness): a failing CHECK prints the
// expression and its numbers, the runner ends with "N passed, N failed" and exits non-zero on
// failure. C++ so that Eigen values can be printed.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

namespace check {

inline int& failures() {
    static int n = 0;
    return n;
}
inline int& passed() {
    static int n = 0;
    return n;
}
inline int& failed() {
    static int n = 0;
    return n;
}

inline void run(const char* name, const std::function<void()>& fn) {
    const int before = failures();
    fn();
    if (failures() == before) {
        ++passed();
        std::printf("ok   %s\n", name);
    } else {
        ++failed();
        std::printf("FAIL %s\n", name);
    }
    std::fflush(stdout);
}

inline int summary(const char* suite) {
    std::printf("%s: %d passed, %d failed\n", suite, passed(), failed());
    return failed() ? 1 : 0;
}

}  // namespace check

#define CHECK(cond)                                                                  \
    do {                                                                             \
        if (!(cond)) {                                                               \
            std::printf("  FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);             \
            ++check::failures();                                                     \
        }                                                                            \
    } while (0)

#define CHECK_NEAR(got, want, tol)                                                   \
    do {                                                                             \
        const double g_ = (got), w_ = (want), t_ = (tol);                            \
        if (!(std::fabs(g_ - w_) <= t_)) {                                           \
            std::printf("  FAIL %s:%d: %s = %.12g, want %.12g +- %.3g\n", __FILE__,   \
                        __LINE__, #got, g_, w_, t_);                                 \
            ++check::failures();                                                     \
        }                                                                            \
    } while (0)

#define CHECK_LE(got, bound)                                                         \
    do {                                                                             \
        const double g_ = (got), b_ = (bound);                                       \
        if (!(g_ <= b_)) {                                                           \
            std::printf("  FAIL %s:%d: %s = %.12g, want <= %.12g\n", __FILE__,        \
                        __LINE__, #got, g_, b_);                                     \
            ++check::failures();                                                     \
        }                                                                            \
    } while (0)

#define RUN(fn) check::run(#fn, fn)
