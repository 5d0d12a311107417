// fallback.cpp - closest admissible reach towards the wall (see fallback.hpp).
#include "wb/planner/fallback.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wb/planner/feasibility.hpp"
#include "wb/planner/posture_cost.hpp"

namespace wb::planner {

namespace {

// Distance-like score of the hand to the wall [m]; a hand through the wall (h > 0) counts 10x,
// so that a posture short of the wall wins over one that would push into it. An elbow through
// the wall (eq. 16) counts 1000x: it is only accepted when no posture keeps it behind the wall.
double gap_score(const Problem& p, const Vec2& q) {
    const Vec2 a = q.cwiseMax(p.arm.q_min).cwiseMin(p.arm.q_max);
    if (a != q) return std::numeric_limits<double>::infinity();
    const ArmPose pose = forward_kinematics(p.arm, q);
    const double g = wall_function(p, pose.elbow);
    const double h = wall_function(p, pose.hand);
    return (h <= 0 ? -h : 10 * h) + 1000 * std::max(0.0, g);
}

}  // namespace

void fallback_posture(const Problem& p, Result* r) {
    // Coarse grid over the joint box, then a compass search from the best grid point: only run
    // on the failure path, bounded work (64 x 32 + at most 4 * 60 evaluations).
    constexpr int kN1 = 64, kN2 = 32;
    const Vec2 lo = p.arm.q_min, span = p.arm.q_max - p.arm.q_min;
    Vec2 best = 0.5 * (p.arm.q_min + p.arm.q_max);
    double best_score = std::numeric_limits<double>::infinity();
    int evaluations = 0;
    for (int i = 0; i < kN1; ++i) {
        for (int j = 0; j < kN2; ++j) {
            const Vec2 q = lo + Vec2(span[0] * i / (kN1 - 1), span[1] * j / (kN2 - 1));
            const double s = gap_score(p, q);
            ++evaluations;
            if (s < best_score) best_score = s, best = q;
        }
    }
    Vec2 step = Vec2(span[0] / (kN1 - 1), span[1] / (kN2 - 1));
    for (int it = 0; it < 60 && step.maxCoeff() > 1e-9; ++it) {
        bool moved = false;
        for (int k = 0; k < 4; ++k) {
            Vec2 q = best;
            q[k / 2] += (k % 2 ? -1.0 : 1.0) * step[k / 2];
            const double s = gap_score(p, q);
            ++evaluations;
            if (s < best_score) best_score = s, best = q, moved = true;
        }
        if (!moved) step *= 0.5;
    }
    const CostNorm norm(p.k_cd, p.norm);
    const PostureStiffness s =
        best_stiffness(norm, forward_kinematics(p.arm, best).jacobian, compliance_box(p));
    finish_result(p, best, active_stiffness(p, s.c), r);
    r->fallback = true;
    r->evaluations += evaluations;
}

}  // namespace wb::planner
