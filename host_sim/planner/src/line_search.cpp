// line_search.cpp - Brent's 1-D minimiser (after Brent 1973, "Algorithms for minimization
// without derivatives", ch. 5) and a predicate bisection.
#include "wb/planner/line_search.hpp"

#include <cmath>

namespace wb::planner {

LineMinimum brent_minimize(const std::function<double(double)>& f, double a, double b,
                           double tol_abs, int max_iterations) {
    constexpr double kGolden = 0.3819660112501051;  // (3 - sqrt 5) / 2
    constexpr double kEps = 1.4901161193847656e-08;  // sqrt(double epsilon)
    LineMinimum out;
    double x = a + kGolden * (b - a), w = x, v = x;
    double fx = f(x), fw = fx, fv = fx;
    out.evaluations = 1;
    double d = 0, e = 0;
    for (int it = 0; it < max_iterations; ++it) {
        out.iterations = it + 1;
        const double m = 0.5 * (a + b);
        const double tol = kEps * std::fabs(x) + tol_abs;
        const double tol2 = 2 * tol;
        if (std::fabs(x - m) <= tol2 - 0.5 * (b - a)) break;
        bool golden = true;
        if (std::fabs(e) > tol && std::isfinite(fx) && std::isfinite(fw) && std::isfinite(fv)) {
            // Parabola through (v, fv), (w, fw), (x, fx).
            double r = (x - w) * (fx - fv);
            double q = (x - v) * (fx - fw);
            double p = (x - v) * q - (x - w) * r;
            q = 2 * (q - r);
            if (q > 0) p = -p;
            q = std::fabs(q);
            const double e_old = e;
            e = d;
            if (std::fabs(p) < std::fabs(0.5 * q * e_old) && p > q * (a - x) && p < q * (b - x)) {
                d = p / q;
                const double u = x + d;
                if (u - a < tol2 || b - u < tol2) d = x < m ? tol : -tol;
                golden = false;
            }
        }
        if (golden) {
            e = (x < m ? b : a) - x;
            d = kGolden * e;
        }
        const double u = std::fabs(d) >= tol ? x + d : x + (d > 0 ? tol : -tol);
        const double fu = f(u);
        ++out.evaluations;
        if (fu <= fx) {
            (u < x ? b : a) = x;
            v = w, fv = fw;
            w = x, fw = fx;
            x = u, fx = fu;
        } else {
            (u < x ? a : b) = u;
            if (fu <= fw || w == x) {
                v = w, fv = fw;
                w = u, fw = fu;
            } else if (fu <= fv || v == x || v == w) {
                v = u, fv = fu;
            }
        }
    }
    out.x = x;
    out.f = fx;
    return out;
}

double bisect_boundary(const std::function<bool(double)>& ok, double good, double bad,
                       double tol, int* evaluations) {
    while (std::fabs(bad - good) > tol) {
        const double mid = 0.5 * (good + bad);
        if (mid == good || mid == bad) break;
        ++*evaluations;
        if (ok(mid)) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    return good;
}

}  // namespace wb::planner
