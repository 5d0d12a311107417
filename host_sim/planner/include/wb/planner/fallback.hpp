// fallback.hpp - the documented safe answer when no posture satisfies eq. 13-16.
//
// When the wall is out of reach (too far, or too steep for the elbow limits) or every
// hand-on-wall posture violates the joint limits / elbow constraint, the planner still returns
// an executable command, flagged feasible = false, fallback = true, with the status saying why:
//   q     the posture within the joint limits (eq. 15) whose hand is closest to the wall line,
//         hand short of the wall preferred over hand through it, elbow kept behind the wall
//         (eq. 16) whenever any posture allows it: the arm reaches as far
//         towards the wall as it can, so contact still happens if the robot keeps falling or
//         the wall is nearer than estimated (the paper: wall known to a few centimetres);
//   k_qi  the exact best stiffness (inner QP) at that posture, so that if contact happens the
//         arm is as close to the desired ellipse as that posture allows.
// The residuals then report the remaining hand-wall gap.
#pragma once

#include "wb/planner/problem.hpp"

namespace wb::planner {

// Fills q, k_qi and all derived fields of r; sets fallback = true. Status/message are the
// caller's.
void fallback_posture(const Problem& p, Result* r);

}  // namespace wb::planner
