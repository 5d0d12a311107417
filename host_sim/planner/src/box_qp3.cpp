// box_qp3.cpp - the 3-variable box QP as the interior solution or the best of six faces, each
// face solved by the 2-variable solve_box_qp.
#include "wb/planner/box_qp3.hpp"

#include <Eigen/Cholesky>

namespace wb::planner {

BoxQp3Solution solve_box_qp3(const Mat3& h_in, const Vec3& g, const Vec3& lo, const Vec3& hi) {
    const Mat3 h = 0.5 * (h_in + h_in.transpose());
    auto f = [&](const Vec3& x) { return x.dot(h * x) - 2 * g.dot(x); };
    const Eigen::LDLT<Mat3> ldlt(h);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive() &&
        ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff()) {
        const Vec3 x = ldlt.solve(g);
        if ((x.array() >= lo.array()).all() && (x.array() <= hi.array()).all()) {
            return {x, -g.dot(x)};
        }
    }
    BoxQp3Solution best{lo, f(lo)};
    for (int k = 0; k < 3; ++k) {
        // The two free variables i, j with x_k = v: f = x'^T H' x' - 2 (g' - H'_k v)^T x' + ...
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        Mat2 h2;
        h2 << h(i, i), h(i, j), h(j, i), h(j, j);
        for (double v : {lo[k], hi[k]}) {
            const Vec2 g2(g[i] - h(i, k) * v, g[j] - h(j, k) * v);
            const BoxQpSolution s = solve_box_qp(h2, g2, Vec2(lo[i], lo[j]), Vec2(hi[i], hi[j]));
            Vec3 x;
            x[k] = v, x[i] = s.x[0], x[j] = s.x[1];
            const double fx = f(x);
            if (fx < best.f) best = {x, fx};
        }
    }
    return best;
}

}  // namespace wb::planner
