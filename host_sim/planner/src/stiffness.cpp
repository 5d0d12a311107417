// stiffness.cpp - eq. 9, 10 and 17 and small SPD helpers.
#include "wb/planner/stiffness.hpp"

#include <cmath>

namespace wb::planner {

Mat2 stiffness_from_ellipse(double lambda1, double lambda2, double theta) {
    const double c = std::cos(theta), s = std::sin(theta);
    Mat2 r;
    r << c, -s, s, c;
    return r * Vec2(lambda1, lambda2).asDiagonal() * r.transpose();
}

bool is_symmetric_positive_definite(const Mat2& k, double rel_tol) {
    if (!k.allFinite()) return false;
    const double scale = k.cwiseAbs().maxCoeff();
    if (!(scale > 0)) return false;
    if (std::fabs(k(0, 1) - k(1, 0)) > rel_tol * scale) return false;
    // Sylvester's criterion on the symmetric part.
    const double off = 0.5 * (k(0, 1) + k(1, 0));
    return k(0, 0) > 0 && k(0, 0) * k(1, 1) - off * off > 0;
}

Mat2 spd_sqrt(const Mat2& k) {
    const double s = std::sqrt(k.determinant());
    const double t = std::sqrt(k.trace() + 2 * s);
    return (k + s * Mat2::Identity()) / t;
}

double series_stiffness(double k_qf, double k_qi) { return k_qf * k_qi / (k_qf + k_qi); }

double joint_compliance(double k_qf, double k_qi) { return 1.0 / k_qf + 1.0 / k_qi; }

double active_stiffness_from_compliance(double k_qf, double c) { return 1.0 / (c - 1.0 / k_qf); }

Mat2 cartesian_compliance(const Mat2& jacobian, const Vec2& joint_compliances) {
    return jacobian * joint_compliances.asDiagonal() * jacobian.transpose();
}

}  // namespace wb::planner
