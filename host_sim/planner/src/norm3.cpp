// norm3.cpp - cost(C) = ||M1 C M2 - B||_F in 3-D, the weightings of norm.cpp.
#include "wb/planner/norm3.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "norm_factors.hpp"

namespace wb::planner {

bool is_symmetric_positive_definite3(const Mat3& k, double rel_tol) {
    if (!k.allFinite()) return false;
    const double scale = k.cwiseAbs().maxCoeff();
    if (!(scale > 0)) return false;
    if ((k - k.transpose()).cwiseAbs().maxCoeff() > rel_tol * scale) return false;
    const Eigen::LLT<Mat3> llt(0.5 * (k + k.transpose()));
    return llt.info() == Eigen::Success;
}

Mat3 spd_sqrt3(const Mat3& k) {
    const Eigen::SelfAdjointEigenSolver<Mat3> es(0.5 * (k + k.transpose()));
    return es.operatorSqrt();
}

CostNorm3::CostNorm3(const Mat3& k_cd, NormKind kind) : kind_(kind) {
    norm_factors(k_cd, kind, [](const Mat3& k) { return spd_sqrt3(k); }, &m1_, &m2_, &b_);
}

double CostNorm3::squared(const Mat3& c_c) const { return (m1_ * c_c * m2_ - b_).squaredNorm(); }

double CostNorm3::value(const Mat3& c_c) const { return std::sqrt(squared(c_c)); }

CostQuadratic3 CostNorm3::quadratic(const Mat3& jacobian) const {
    // As norm.cpp: M1 j j^T M2 = u v^T, <u_i v_i^T, u_k v_k^T> = (u_i . u_k)(v_i . v_k).
    const Mat3 u = m1_ * jacobian, v = m2_.transpose() * jacobian;
    CostQuadratic3 q;
    q.h = (u.transpose() * u).cwiseProduct(v.transpose() * v);
    for (int i = 0; i < 3; ++i) q.g[i] = u.col(i).dot(b_ * v.col(i));
    q.r = b_.squaredNorm();
    return q;
}

}  // namespace wb::planner
