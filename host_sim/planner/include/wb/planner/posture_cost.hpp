// posture_cost.hpp - the stiffness half of eq. 19 at a fixed posture, solved exactly.
//
// With c_j = 1/k_qj = 1/k_qfj + 1/k_qij (eq. 17), C_C = sum_j c_j j_j j_j^T (eq. 9) is linear in
// c, the squared norm is a convex quadratic in c (norm.hpp) and eq. 18 is the box
// [1/k_qf + 1/k_qimax, 1/k_qf + 1/k_qimin]. So the best stiffness for a posture is one exact
// 2-variable box QP, and the posture search only has to explore the posture.
#pragma once

#include "wb/planner/box_qp.hpp"
#include "wb/planner/norm.hpp"
#include "wb/planner/problem.hpp"

namespace wb::planner {

struct ComplianceBox {
    Vec2 lo;  // stiffest: k_qi = k_qi_max
    Vec2 hi;  // most compliant: k_qi = k_qi_min
};

ComplianceBox compliance_box(const Problem& p);

struct PostureStiffness {
    Vec2 c;          // total joint compliances [rad/Nm]
    double cost_sq;  // squared cost at the best c (for ranking; may carry rounding near 0)
};

PostureStiffness best_stiffness(const CostNorm& norm, const Mat2& jacobian,
                                const ComplianceBox& box);

// k_qi from the total compliances, clamped into eq. 18 against rounding at the box faces.
Vec2 active_stiffness(const Problem& p, const Vec2& c);

}  // namespace wb::planner
