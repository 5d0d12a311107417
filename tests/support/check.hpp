// check.hpp - the assertion harness of the C++ test programs (planner, simulation), header-only.
//
// Same output shape as tests/support/check.h (the C harness): each case prints "ok" or "FAIL"
// with its wall time, a failing CHECK prints the expression and its numbers, and the program
// ends with "<suite>: N passed, N failed" and a non-zero exit status on failure.
#pragma once

#include <chrono>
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
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (failures() == before) {
        ++passed();
        std::printf("ok   %s (%.2f s)\n", name, s);
    } else {
        ++failed();
        std::printf("FAIL %s (%.2f s)\n", name, s);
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
