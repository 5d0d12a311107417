// stiffness.hpp - the stiffness relations of the paper: eq. 9, 10 and 17.
#pragma once

#include "wb/planner/arm2r.hpp"

namespace wb::planner {

// Eq. 10: K_Cd = R(theta) diag(lambda1, lambda2) R(theta)^T. The paper calls R "R_z"; in the
// sagittal XZ plane it is the in-plane rotation, theta measured from +x towards +z, so theta is
// the direction of the lambda1 axis. [N/m]
Mat2 stiffness_from_ellipse(double lambda1, double lambda2, double theta);

// True when K is finite, symmetric to rel_tol * |K| and positive definite.
bool is_symmetric_positive_definite(const Mat2& k, double rel_tol = 1e-9);

// Principal square root of a symmetric positive definite 2x2 matrix (closed form:
// sqrt(K) = (K + s I) / t with s = sqrt(det K), t = sqrt(tr K + 2 s)).
Mat2 spd_sqrt(const Mat2& k);

// Eq. 17: series spring of the passive k_qf and active k_qi elements, k = kf ki / (kf + ki).
double series_stiffness(double k_qf, double k_qi);

// The same relation in compliances, c = 1/k = 1/k_qf + 1/k_qi: series compliances add, which is
// what makes the Cartesian compliance linear in the decision variables (see posture_cost.hpp).
double joint_compliance(double k_qf, double k_qi);
// Inverse of joint_compliance: the active stiffness that gives the total compliance c.
double active_stiffness_from_compliance(double k_qf, double c);

// Eq. 9: C_C = J K_q^-1 J^T = sum_j c_j j_j j_j^T, with c_j the total joint compliances.
Mat2 cartesian_compliance(const Mat2& jacobian, const Vec2& joint_compliances);

}  // namespace wb::planner
