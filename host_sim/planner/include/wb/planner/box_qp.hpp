// box_qp.hpp - exact minimum of a convex quadratic in two variables over a box.
//
// The inner problem of eq. 19: at a fixed posture the squared cost is c^T H c - 2 g^T c + r in
// the joint compliances c (norm.hpp), and eq. 18 bounds c to a box. Two unknowns make the exact
// active-set enumeration cheaper than any iterative solver: the unconstrained minimiser if it is
// inside, else the best of the four edges (each a clamped 1-D minimum; corners included).
#pragma once

#include "wb/planner/arm2r.hpp"

namespace wb::planner {

struct BoxQpSolution {
    Vec2 x;
    double f = 0;  // x^T H x - 2 g^T x (without the constant)
};

// H symmetric positive semi-definite, lo <= hi componentwise.
BoxQpSolution solve_box_qp(const Mat2& h, const Vec2& g, const Vec2& lo, const Vec2& hi);

}  // namespace wb::planner
