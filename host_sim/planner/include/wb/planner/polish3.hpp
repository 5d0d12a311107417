// polish3.hpp - local refinement of a 3-D eq. 19 posture: NLopt SLSQP over q = [q1, r, q2].
//
// The objective is V(q) = the exact best squared cost at posture q (StiffnessSolver3: the
// stiffness half stays the exact box QP, SLSQP only moves the posture); V is C1 (the minimum of
// a strictly convex QP over a fixed box), its gradient central differences. The wall plane
// (eq. 13) is an equality and the elbow (eq. 16) an inequality, both with analytic gradients,
// eq. 15 the bounds. The end point is projected exactly onto the wall (the forearm circle for
// its (q1, r), the root nearest its q2) and re-checked; the start is returned if nothing better.
#pragma once

#include "wb/planner/posture3.hpp"

namespace wb::planner {

struct Polished3 {
    Vec3 q;
    double cost_sq;
    int evaluations = 0;
};

// start must be admissible and on the wall (wall_posture3); start_cost_sq its V.
Polished3 polish_posture3(const Problem3& p, const StiffnessSolver3& stiffness, const Vec3& start,
                          double start_cost_sq, double xtol_rel, int max_evaluations);

}  // namespace wb::planner
