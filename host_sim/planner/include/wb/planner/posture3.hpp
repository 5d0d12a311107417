// posture3.hpp - the pieces every eq. 19 3-D method shares: the exact best stiffness at a
// posture, the hand-on-plane posture for given shoulder angles, the re-check of an answer.
#pragma once

#include "wb/planner/box_qp3.hpp"
#include "wb/planner/posture_cost.hpp"
#include "wb/planner/problem3.hpp"

namespace wb::planner {

struct PostureStiffness3 {
    Vec3 c;          // joint compliances [rad/Nm] (planar: c[1] = the roll's at k_qi_max, unused)
    double cost_sq;  // squared cost at the best c
};

// The stiffness half of eq. 19 at a fixed posture: C_C = sum_j c_j j_j j_j^T is linear in the
// compliances c_j = 1/k_qf + 1/k_qi (eq. 17), the squared norm a convex quadratic in c, eq. 18
// a box: solve_box_qp3 (planar: posture_cost.hpp's best_stiffness on the sagittal block).
class StiffnessSolver3 {
public:
    explicit StiffnessSolver3(const Problem3& p);
    PostureStiffness3 best(const Mat3& jacobian) const;
    // The cost of given compliances (finish_result3's, not the QP's objective).
    double cost(const Mat3& jacobian, const Vec3& c) const;

private:
    bool planar_;
    CostNorm3 norm3_;
    CostNorm norm2_;
    Vec3 lo_, hi_;
    ComplianceBox box2_;
};

// For shoulder angles (q1, r) the elbow is fixed and the hand lies on the forearm's circle
// about it (radius |fore|, in the rolled XZ plane); root = +1 / -1 picks the intersection with
// the wall plane further up / down that plane's circle. False when the circle misses the wall.
// q2 is in (-pi, pi]; limits not applied.
bool wall_posture3(const Problem3& p, double q1, double r, int root, Vec3* q);

// Eq. 15 and 16 at q (eq. 13 is the caller's: wall_posture3 puts the hand on the plane).
bool posture_admissible3(const Problem3& p, const Vec3& q);

// Elbow position's Jacobian d elbow / dq (the elbow column is 0).
Mat3 elbow_jacobian3(const Arm3Model& arm, const Vec3& q, const Vec3& elbow);

// k_qi from the compliances, clamped into eq. 18 against rounding (planar: roll at k_qi_max).
Vec3 active_stiffness3(const Problem3& p, const Vec3& c);

// Every derived field of the result from q and k_qi, the residuals and feasible judged with
// feasibility.hpp's Tolerances. Does not touch status, method, counters, timing.
void finish_result3(const Problem3& p, const Vec3& q, const Vec3& k_qi, Result3* r);

}  // namespace wb::planner
