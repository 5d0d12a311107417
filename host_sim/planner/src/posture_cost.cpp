// posture_cost.cpp - exact best joint stiffness at a fixed posture (inner problem of eq. 19).
#include "wb/planner/posture_cost.hpp"

#include <algorithm>

#include "wb/planner/stiffness.hpp"

namespace wb::planner {

ComplianceBox compliance_box(const Problem& p) {
    ComplianceBox box;
    for (int j = 0; j < 2; ++j) {
        box.lo[j] = joint_compliance(p.k_qf[j], p.k_qi_max[j]);
        box.hi[j] = joint_compliance(p.k_qf[j], p.k_qi_min[j]);
    }
    return box;
}

PostureStiffness best_stiffness(const CostNorm& norm, const Mat2& jacobian,
                                const ComplianceBox& box) {
    const CostQuadratic q = norm.quadratic(jacobian.col(0), jacobian.col(1));
    const BoxQpSolution s = solve_box_qp(q.h, q.g, box.lo, box.hi);
    return {s.x, s.f + q.r};
}

Vec2 active_stiffness(const Problem& p, const Vec2& c) {
    Vec2 k;
    for (int j = 0; j < 2; ++j) {
        k[j] = std::clamp(active_stiffness_from_compliance(p.k_qf[j], c[j]), p.k_qi_min[j],
                          p.k_qi_max[j]);
    }
    return k;
}

}  // namespace wb::planner
