// box_qp3.hpp - exact minimum of a convex quadratic in three variables over a box.
//
// The stiffness half of eq. 19 for the three-joint arm (posture_cost.hpp in 3-D). The
// unconstrained minimiser if it is inside the box; otherwise the minimum of a convex function
// lies on the box's boundary, the union of its six faces, and on each face (one variable at a
// bound) the problem is the exact 2-variable box QP of box_qp.hpp.
#pragma once

#include "wb/planner/arm3.hpp"
#include "wb/planner/box_qp.hpp"

namespace wb::planner {

struct BoxQp3Solution {
    Vec3 x;
    double f = 0;  // x^T H x - 2 g^T x (without the constant)
};

// H symmetric positive semi-definite, lo <= hi componentwise.
BoxQp3Solution solve_box_qp3(const Mat3& h, const Vec3& g, const Vec3& lo, const Vec3& hi);

}  // namespace wb::planner
