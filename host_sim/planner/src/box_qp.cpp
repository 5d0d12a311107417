// box_qp.cpp - exact 2-variable box-constrained convex QP, in plain scalars (it runs once per
// posture sample, so it is the inner loop of the default method).
#include "wb/planner/box_qp.hpp"

#include <algorithm>

namespace wb::planner {

namespace {

struct Qp {
    double h00, h01, h11, g0, g1;
    double f(double x0, double x1) const {
        return h00 * x0 * x0 + 2 * h01 * x0 * x1 + h11 * x1 * x1 - 2 * (g0 * x0 + g1 * x1);
    }
};

}  // namespace

BoxQpSolution solve_box_qp(const Mat2& h, const Vec2& g, const Vec2& lo, const Vec2& hi) {
    const Qp q{h(0, 0), 0.5 * (h(0, 1) + h(1, 0)), h(1, 1), g[0], g[1]};
    // Strictly convex case: the unconstrained minimiser H^-1 g, if it lies in the box.
    const double det = q.h00 * q.h11 - q.h01 * q.h01;
    if (det > 1e-12 * q.h00 * q.h11) {
        const double x0 = (q.h11 * q.g0 - q.h01 * q.g1) / det;
        const double x1 = (q.h00 * q.g1 - q.h01 * q.g0) / det;
        if (x0 >= lo[0] && x0 <= hi[0] && x1 >= lo[1] && x1 <= hi[1]) {
            return {Vec2(x0, x1), -(q.g0 * x0 + q.g1 * x1)};
        }
    }
    // Otherwise (or when H is singular: a minimiser line always meets the boundary too) the
    // minimum of a convex function over the box lies on one of its four edges; on each edge the
    // 1-D minimum is the clamped stationary point (corners included). Zero curvature along an
    // edge (a zero Jacobian column) makes it linear: both ends are tried then.
    double best_f = q.f(lo[0], lo[1]), b0 = lo[0], b1 = lo[1];
    auto consider = [&](double x0, double x1) {
        const double f = q.f(x0, x1);
        if (f < best_f) best_f = f, b0 = x0, b1 = x1;
    };
    for (double x0 : {lo[0], hi[0]}) {  // edges x0 = const, free x1
        if (q.h11 > 0) {
            consider(x0, std::clamp((q.g1 - q.h01 * x0) / q.h11, lo[1], hi[1]));
        } else {
            consider(x0, lo[1]);
            consider(x0, hi[1]);
        }
    }
    for (double x1 : {lo[1], hi[1]}) {  // edges x1 = const, free x0
        if (q.h00 > 0) {
            consider(std::clamp((q.g0 - q.h01 * x1) / q.h00, lo[0], hi[0]), x1);
        } else {
            consider(lo[0], x1);
            consider(hi[0], x1);
        }
    }
    return {Vec2(b0, b1), best_f};
}

}  // namespace wb::planner
