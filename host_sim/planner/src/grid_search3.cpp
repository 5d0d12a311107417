// grid_search3.cpp - grids of hand-on-wall postures, their local minima, their polish.
#include "wb/planner/grid_search3.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wb::planner {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

bool Best3::found() const { return std::isfinite(cost_sq); }

std::vector<int> grid_local_minima(const PostureGrid3& g) {
    std::vector<int> out;
    for (int i = 0; i < g.rows; ++i) {
        for (int j = 0; j < g.cols; ++j) {
            const double f = g.points[i * g.cols + j].cost_sq;
            if (!std::isfinite(f)) continue;
            bool minimum = true;
            for (int di = -1; di <= 1 && minimum; ++di) {
                for (int dj = -1; dj <= 1; ++dj) {
                    const int a = i + di, b = j + dj;
                    if ((di || dj) && a >= 0 && a < g.rows && b >= 0 && b < g.cols &&
                        g.points[a * g.cols + b].cost_sq < f) {
                        minimum = false;
                        break;
                    }
                }
            }
            if (minimum) out.push_back(i * g.cols + j);
        }
    }
    std::sort(out.begin(), out.end(),
              [&](int a, int b) { return g.points[a].cost_sq < g.points[b].cost_sq; });
    return out;
}

PostureGrid3 shoulder_grid3(const Problem3& p, const StiffnessSolver3& s, int root, int n_pitch,
                            int n_roll, int* evaluations) {
    PostureGrid3 g;
    const double r_lo = p.arm.q_min[1], r_hi = p.arm.q_max[1];
    g.rows = std::max(2, n_pitch);
    g.cols = r_hi > r_lo ? std::max(2, n_roll) : 1;
    g.points.resize(static_cast<std::size_t>(g.rows) * g.cols);
    for (int i = 0; i < g.rows; ++i) {
        const double q1 = p.arm.q_min[0] + (p.arm.q_max[0] - p.arm.q_min[0]) * i / (g.rows - 1);
        for (int j = 0; j < g.cols; ++j) {
            const double r = g.cols == 1 ? r_lo : r_lo + (r_hi - r_lo) * j / (g.cols - 1);
            GridPoint3& pt = g.points[i * g.cols + j];
            pt.cost_sq = kInf;
            if (!wall_posture3(p, q1, r, root, &pt.q) || !posture_admissible3(p, pt.q)) continue;
            ++*evaluations;
            pt.cost_sq = s.best(forward_kinematics3(p.arm, pt.q).jacobian).cost_sq;
        }
    }
    return g;
}

PostureGrid3 elbow_limit_grid3(const Problem3& p, const StiffnessSolver3& s, int n,
                               int* evaluations) {
    PostureGrid3 g;
    g.rows = 2, g.cols = std::max(4, n);
    g.points.assign(static_cast<std::size_t>(g.rows) * g.cols, GridPoint3{Vec3::Zero(), kInf});
    const ArmModel planar = planar_arm(p.arm);
    const Vec3 t1 = (std::fabs(p.normal.y()) < 0.9 ? p.normal.cross(Vec3::UnitY())
                                                   : p.normal.cross(Vec3::UnitX()))
                        .normalized();
    const Vec3 t2 = p.normal.cross(t1);
    for (int row = 0; row < 2; ++row) {
        const double q2 = row == 0 ? p.arm.q_min[2] : p.arm.q_max[2];
        const double reach2 = planar.l1 * planar.l1 + planar.l2 * planar.l2 +
                              2 * planar.l1 * planar.l2 * std::cos(q2);
        const double radius2 = reach2 - p.rho * p.rho;
        if (!(radius2 > 0)) continue;
        const double radius = std::sqrt(radius2);
        for (int j = 0; j < g.cols; ++j) {
            const double a = 2 * 3.14159265358979323846 * j / g.cols;
            Vec3 q[4];
            const int m = inverse_kinematics3(
                p.arm, p.rho * p.normal + radius * (std::cos(a) * t1 + std::sin(a) * t2), q);
            GridPoint3& pt = g.points[row * g.cols + j];
            for (int b = 0; b < m; ++b) {
                Vec3 v = q[b];
                if (std::fabs(v[2] - q2) > 1e-6) continue;  // the other elbow sign
                v[2] = q2;
                // A pinned roll is met only to rounding by the circle's points at y = 0.
                if (std::fabs(v[1] - p.arm.q_min[1]) < 1e-12) v[1] = p.arm.q_min[1];
                if (std::fabs(v[1] - p.arm.q_max[1]) < 1e-12) v[1] = p.arm.q_max[1];
                if (v[0] < p.arm.q_min[0]) v[0] += 2 * 3.14159265358979323846;
                if (!posture_admissible3(p, v)) continue;
                ++*evaluations;
                const double f = s.best(forward_kinematics3(p.arm, v).jacobian).cost_sq;
                if (f < pt.cost_sq) pt = {v, f};
            }
        }
    }
    return g;
}

Best3 polish_grid_minima(const Problem3& p, const StiffnessSolver3& s,
                         const std::vector<PostureGrid3>& grids, int starts, double xtol_rel,
                         int max_evaluations) {
    std::vector<const GridPoint3*> seeds;
    for (const PostureGrid3& g : grids) {
        for (int k : grid_local_minima(g)) seeds.push_back(&g.points[k]);
    }
    std::sort(seeds.begin(), seeds.end(),
              [](const GridPoint3* a, const GridPoint3* b) { return a->cost_sq < b->cost_sq; });
    Best3 best;
    best.cost_sq = kInf;
    const int n = std::min<int>(starts, static_cast<int>(seeds.size()));
    for (int k = 0; k < n; ++k) {
        const Polished3 r =
            polish_posture3(p, s, seeds[k]->q, seeds[k]->cost_sq, xtol_rel, max_evaluations);
        best.evaluations += r.evaluations;
        if (r.cost_sq < best.cost_sq) best.q = r.q, best.cost_sq = r.cost_sq;
    }
    return best;
}

}  // namespace wb::planner
