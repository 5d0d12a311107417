// paper_objective.cpp - f, h, g of eq. 19 and their analytic gradients.
#include "wb/planner/paper_objective.hpp"

#include <cmath>

#include "wb/planner/feasibility.hpp"
#include "wb/planner/stiffness.hpp"

namespace wb::planner {

PaperObjective::PaperObjective(const Problem& p)
    : p_(p), norm_(p.k_cd, p.norm), length_(p.arm.l1 + p.arm.l2) {}

Vec2 PaperObjective::stiffness(const double* x) const {
    return Vec2(x[2] * p_.k_qi_max[0], x[3] * p_.k_qi_max[1]);
}

double PaperObjective::cost(const double* x, double* grad) const {
    const Vec2 k_qi = stiffness(x);
    // Eq. 17 in compliances: c = 1/k_qf + 1/k_qi.
    const Vec2 c(joint_compliance(p_.k_qf[0], k_qi[0]), joint_compliance(p_.k_qf[1], k_qi[1]));
    const ArmPose pose = forward_kinematics(p_.arm, Vec2(x[0], x[1]));
    const Vec2 j1 = pose.jacobian.col(0), j2 = pose.jacobian.col(1);
    const Mat2 c_c = c[0] * j1 * j1.transpose() + c[1] * j2 * j2.transpose();  // eq. 9
    if (grad) {
        const Mat2 g = norm_.gradient_of_squared(c_c);
        // dC/dq_k = sum_j c_j (dj_j j_j^T + j_j dj_j^T) and, with j1 = perp(hand),
        // j2 = perp(hand - elbow), perp(perp(v)) = -v: dj1/dq1 = -hand,
        // dj1/dq2 = dj2/dq1 = dj2/dq2 = -(hand - elbow). <G, a b^T + b a^T> = 2 a.G b.
        const Vec2 fore = pose.hand - pose.elbow;
        const Vec2 gj1 = g * j1, gj2 = g * j2;
        grad[0] = -2 * (c[0] * gj1.dot(pose.hand) + c[1] * gj2.dot(fore));
        grad[1] = -2 * (c[0] * gj1.dot(fore) + c[1] * gj2.dot(fore));
        // dC/dc_j = j_j j_j^T and dc_j/du_j = -1 / (u_j^2 k_qimax_j).
        grad[2] = j1.dot(gj1) * (-1.0 / (x[2] * x[2] * p_.k_qi_max[0]));
        grad[3] = j2.dot(gj2) * (-1.0 / (x[3] * x[3] * p_.k_qi_max[1]));
    }
    return norm_.squared(c_c);
}

double PaperObjective::wall(const double* x, double* grad) const {
    const ArmPose pose = forward_kinematics(p_.arm, Vec2(x[0], x[1]));
    if (grad) {
        for (int k = 0; k < 2; ++k) {
            grad[k] = (pose.jacobian(0, k) - p_.mu * pose.jacobian(1, k)) / length_;
        }
        grad[2] = grad[3] = 0;
    }
    return wall_function(p_, pose.hand) / length_;
}

double PaperObjective::elbow(const double* x, double* grad) const {
    const Vec2 e(p_.arm.l1 * std::cos(x[0]), p_.arm.l1 * std::sin(x[0]));
    if (grad) {
        // de/dq1 = perp(e) = (-e_z, e_x); the elbow does not depend on q2.
        grad[0] = (-e.y() - p_.mu * e.x()) / length_;
        grad[1] = grad[2] = grad[3] = 0;
    }
    return wall_function(p_, e) / length_;
}

}  // namespace wb::planner
