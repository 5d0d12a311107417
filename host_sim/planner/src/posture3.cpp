// posture3.cpp - best stiffness at a posture, hand-on-plane postures, re-check (3-D eq. 19).
#include "wb/planner/posture3.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "wb/planner/feasibility.hpp"
#include "wb/planner/stiffness.hpp"

namespace wb::planner {

namespace {
constexpr double kPi = 3.14159265358979323846;

Mat2 sagittal(const Mat3& m) {
    Mat2 s;
    s << m(0, 0), m(0, 2), m(2, 0), m(2, 2);
    return s;
}
// Pitch and elbow columns, x and z rows: the planar arm's Jacobian (arm2r.hpp).
Mat2 sagittal_jacobian(const Mat3& j) {
    Mat2 s;
    s << j(0, 0), j(0, 2), j(2, 0), j(2, 2);
    return s;
}

Problem stiffness_problem(const Problem3& p) {
    Problem q;
    q.k_qf = Vec2(p.k_qf[0], p.k_qf[2]);
    q.k_qi_max = Vec2(p.k_qi_max[0], p.k_qi_max[2]);
    q.k_qi_min = Vec2(p.k_qi_min[0], p.k_qi_min[2]);
    return q;
}
}  // namespace

StiffnessSolver3::StiffnessSolver3(const Problem3& p)
    : planar_(p.planar), norm3_(p.k_cd, p.norm), norm2_(sagittal(p.k_cd), p.norm),
      box2_(compliance_box(stiffness_problem(p))) {
    for (int j = 0; j < 3; ++j) {
        lo_[j] = joint_compliance(p.k_qf[j], p.k_qi_max[j]);
        hi_[j] = joint_compliance(p.k_qf[j], p.k_qi_min[j]);
    }
}

PostureStiffness3 StiffnessSolver3::best(const Mat3& jacobian) const {
    if (planar_) {
        const PostureStiffness s = best_stiffness(norm2_, sagittal_jacobian(jacobian), box2_);
        return {Vec3(s.c[0], lo_[1], s.c[1]), s.cost_sq};
    }
    const CostQuadratic3 q = norm3_.quadratic(jacobian);
    const BoxQp3Solution s = solve_box_qp3(q.h, q.g, lo_, hi_);
    return {s.x, s.f + q.r};
}

double StiffnessSolver3::cost(const Mat3& jacobian, const Vec3& c) const {
    if (planar_) {
        const Mat2 j = sagittal_jacobian(jacobian);
        return norm2_.value(cartesian_compliance(j, Vec2(c[0], c[2])));
    }
    return norm3_.value(jacobian * c.asDiagonal() * jacobian.transpose());
}

bool wall_posture3(const Problem3& p, double q1, double r, int root, Vec3* q) {
    // In the shoulder's rolled frame (S = R_y(a1) R_x(r)) the upper arm, the forearm circle and
    // the hand lie in the XZ plane, and the wall is the line n_l . x = rho with n_l = S^T n.
    const UrdfMapping m = urdf_mapping(p.arm);
    const double a1 = -kPi / 2 + m.delta1 - q1;
    const double c1 = std::cos(a1), s1 = std::sin(a1), cr = std::cos(r), sr = std::sin(r);
    const Vec3& n = p.normal;
    // S^T n with S = R_y(a1) R_x(r): first R_y(a1)^T, then R_x(r)^T.
    const double ux = c1 * n.x() - s1 * n.z(), uz = s1 * n.x() + c1 * n.z();
    const double nlx = ux, nlz = -sr * n.y() + cr * uz;
    const double len = std::hypot(nlx, nlz);
    if (!(len > 1e-12)) return false;  // the forearm's plane is parallel to the wall
    const Vec2 nl(nlx / len, nlz / len), tangent(-nl.y(), nl.x());
    const double d = p.rho / len;
    const Vec2 e(p.arm.upper.x(), p.arm.upper.z());
    const double l2 = Vec2(p.arm.fore.x(), p.arm.fore.z()).norm();
    const double gap = d - nl.dot(e);
    const double half2 = l2 * l2 - gap * gap;
    if (!(half2 >= 0)) return false;
    const Vec2 hand = e + gap * nl + (root >= 0 ? 1.0 : -1.0) * std::sqrt(half2) * tangent;
    const Vec2 f = hand - e;
    const double q2 = std::remainder(std::atan2(f.y(), f.x()) - std::atan2(e.y(), e.x()), 2 * kPi);
    *q = Vec3(q1, r, q2);
    return true;
}

bool posture_admissible3(const Problem3& p, const Vec3& q) {
    for (int j = 0; j < 3; ++j) {
        if (q[j] < p.arm.q_min[j] || q[j] > p.arm.q_max[j]) return false;
    }
    return p.normal.dot(forward_kinematics3(p.arm, q).elbow) - p.rho <= 0;
}

Mat3 elbow_jacobian3(const Arm3Model& arm, const Vec3& q, const Vec3& elbow) {
    const Vec3 a = urdf_from_arm3(arm, q);
    const Vec3 roll_axis(std::cos(a[0]), 0, -std::sin(a[0]));  // R_y(a1) x
    Mat3 j;
    j.col(0) = -Vec3::UnitY().cross(elbow);
    j.col(1) = roll_axis.cross(elbow);
    j.col(2).setZero();
    return j;
}

Vec3 active_stiffness3(const Problem3& p, const Vec3& c) {
    Vec3 k;
    for (int j = 0; j < 3; ++j) {
        k[j] = std::clamp(active_stiffness_from_compliance(p.k_qf[j], c[j]), p.k_qi_min[j],
                          p.k_qi_max[j]);
    }
    if (p.planar) k[1] = p.k_qi_max[1];
    return k;
}

void finish_result3(const Problem3& p, const Vec3& q, const Vec3& k_qi, Result3* r) {
    const Arm3Pose pose = forward_kinematics3(p.arm, q);
    r->q = q;
    r->q_urdf = urdf_from_arm3(p.arm, q);
    r->k_qi = k_qi;
    for (int j = 0; j < 3; ++j) r->k_q[j] = series_stiffness(p.k_qf[j], k_qi[j]);
    r->elbow = pose.elbow;
    r->hand = pose.hand;
    Vec3 c = r->k_q.cwiseInverse();
    Mat3 jac = pose.jacobian;
    if (p.planar) jac.col(1).setZero();  // the roll is held: no compliance of its own
    r->c_c = jac * c.asDiagonal() * jac.transpose();
    const double inf = std::numeric_limits<double>::infinity();
    if (p.planar) {
        const Mat2 s = sagittal(r->c_c);
        r->k_c.setZero();
        if (std::fabs(s.determinant()) > 1e-14 * s.squaredNorm()) {
            const Mat2 k = s.inverse();
            r->k_c(0, 0) = k(0, 0), r->k_c(0, 2) = k(0, 1), r->k_c(2, 0) = k(1, 0),
            r->k_c(2, 2) = k(1, 1);
        } else {
            r->k_c.setConstant(inf);
        }
    } else {
        r->k_c = std::fabs(r->c_c.determinant()) > 1e-14 * std::pow(r->c_c.norm(), 3)
                     ? Mat3(r->c_c.inverse())
                     : Mat3::Constant(inf);
    }
    r->cost = StiffnessSolver3(p).cost(pose.jacobian, c);
    Residuals3& res = r->residuals;
    res.wall = p.normal.dot(pose.hand) - p.rho;
    res.elbow = p.normal.dot(pose.elbow) - p.rho;
    res.q_lower = q - p.arm.q_min;
    res.q_upper = p.arm.q_max - q;
    res.k_qi_lower = k_qi - p.k_qi_min;
    res.k_qi_upper = p.k_qi_max - k_qi;
    const Tolerances tol;
    const double k_tol = tol.stiffness * p.k_qi_max.maxCoeff();
    r->feasible = std::fabs(res.wall) <= tol.wall && res.elbow <= tol.elbow &&
                  res.q_lower.minCoeff() >= -tol.joint && res.q_upper.minCoeff() >= -tol.joint &&
                  res.k_qi_lower.minCoeff() >= -k_tol && res.k_qi_upper.minCoeff() >= -k_tol;
}

}  // namespace wb::planner
