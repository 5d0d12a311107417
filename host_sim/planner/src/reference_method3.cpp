// reference_method3.cpp - a slow optimum of 3-D eq. 19 for the tests and the benchmark.
//
// Two dense grids in two charts of the hand-on-wall postures, each with its thin places where
// the other is regular: (a) the shoulder angles (q1, r) on both forearm-circle roots (folds
// where the forearm circle is tangent to the wall), (b) the hand's position on the wall plane,
// every inverse-kinematics branch (arm3.hpp: two elbow signs x two rolls; thin where the arm is
// stretched). The lowest local minima of both are polished by SLSQP with a tighter stop.
#include <cmath>
#include <limits>

#include "methods3.hpp"

namespace wb::planner {

namespace {

// Grid (b): hand = rho n + s t1 + u t2 over the disc the arm can reach, one grid per IK branch.
std::vector<PostureGrid3> plane_grids(const Problem3& p, const StiffnessSolver3& stiffness, int n,
                                      int* evaluations) {
    const ArmModel planar = planar_arm(p.arm);
    const double reach = planar.l1 + planar.l2;
    const double half = std::sqrt(std::max(0.0, reach * reach - p.rho * p.rho));
    // An orthonormal basis of the plane.
    const Vec3 t1 = (std::fabs(p.normal.y()) < 0.9 ? p.normal.cross(Vec3::UnitY())
                                                   : p.normal.cross(Vec3::UnitX()))
                        .normalized();
    const Vec3 t2 = p.normal.cross(t1);
    std::vector<PostureGrid3> grids(4);
    for (PostureGrid3& g : grids) {
        g.rows = g.cols = n;
        g.points.assign(static_cast<std::size_t>(n) * n,
                        GridPoint3{Vec3::Zero(), std::numeric_limits<double>::infinity()});
    }
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
            const double s = -half + 2 * half * i / (n - 1), u = -half + 2 * half * j / (n - 1);
            Vec3 q[4];
            const int m = inverse_kinematics3(p.arm, p.rho * p.normal + s * t1 + u * t2, q);
            for (int b = 0; b < m; ++b) {
                // q1 into the shoulder range's representative (the range is < 2 pi wide).
                Vec3 v = q[b];
                if (v[0] < p.arm.q_min[0]) v[0] += 2 * 3.14159265358979323846;
                if (!posture_admissible3(p, v)) continue;
                ++*evaluations;
                grids[b].points[i * n + j] = {v,
                                              stiffness.best(forward_kinematics3(p.arm, v).jacobian)
                                                  .cost_sq};
            }
        }
    }
    return grids;
}

}  // namespace

Best3 solve_reference3(const Problem3& p, const StiffnessSolver3& s, const SolveOptions3& o) {
    int evaluations = 0;
    std::vector<PostureGrid3> shoulder;
    for (int root : {1, -1}) {
        shoulder.push_back(shoulder_grid3(p, s, root, o.reference_grid_pitch,
                                          o.reference_grid_roll, &evaluations));
    }
    shoulder.push_back(elbow_limit_grid3(p, s, o.reference_grid_pitch, &evaluations));
    Best3 a = polish_grid_minima(p, s, shoulder, o.reference_polish_starts, 1e-14, 2000);
    const std::vector<PostureGrid3> plane =
        plane_grids(p, s, o.reference_grid_pitch, &evaluations);
    Best3 b = polish_grid_minima(p, s, plane, o.reference_polish_starts, 1e-14, 2000);
    Best3 best = b.cost_sq < a.cost_sq ? b : a;
    best.evaluations = a.evaluations + b.evaluations + evaluations;
    return best;
}

}  // namespace wb::planner
