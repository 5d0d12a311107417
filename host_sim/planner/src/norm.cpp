// norm.cpp - cost(C) = ||M1 C M2 - B||_F for the three supported weightings.
#include "wb/planner/norm.hpp"

#include <cmath>

#include "norm_factors.hpp"
#include "wb/planner/stiffness.hpp"

namespace wb::planner {

const char* norm_name(NormKind kind) {
    switch (kind) {
        case NormKind::kWeightedFrobenius: return "weighted_frobenius";
        case NormKind::kFrobenius: return "frobenius";
        case NormKind::kCongruence: return "congruence";
    }
    return "unknown";
}

bool norm_from_name(const std::string& name, NormKind* kind) {
    for (NormKind k : {NormKind::kWeightedFrobenius, NormKind::kFrobenius, NormKind::kCongruence}) {
        if (name == norm_name(k)) {
            *kind = k;
            return true;
        }
    }
    return false;
}

CostNorm::CostNorm(const Mat2& k_cd, NormKind kind) : kind_(kind) {
    norm_factors(k_cd, kind, [](const Mat2& k) { return spd_sqrt(k); }, &m1_, &m2_, &b_);
    b_squared_ = b_.squaredNorm();
}

double CostNorm::squared(const Mat2& c_c) const {
    // Computed from the residual matrix, not from the expanded quadratic, so that a perfect
    // match gives exactly 0 instead of a cancellation error.
    return (m1_ * c_c * m2_ - b_).squaredNorm();
}

double CostNorm::value(const Mat2& c_c) const { return std::sqrt(squared(c_c)); }

Mat2 CostNorm::gradient_of_squared(const Mat2& c_c) const {
    const Mat2 residual = m1_ * c_c * m2_ - b_;
    const Mat2 g = 2.0 * m1_.transpose() * residual * m2_.transpose();
    return 0.5 * (g + g.transpose());
}

CostQuadratic CostNorm::quadratic(const Vec2& j1, const Vec2& j2) const {
    // M1 (j j^T) M2 = u v^T with u = M1 j, v = M2^T j; <u_i v_i^T, u_k v_k^T> = (u_i.u_k)(v_i.v_k).
    const Vec2 u1 = m1_ * j1, u2 = m1_ * j2;
    const Vec2 v1 = m2_.transpose() * j1, v2 = m2_.transpose() * j2;
    CostQuadratic q;
    q.h(0, 0) = u1.squaredNorm() * v1.squaredNorm();
    q.h(1, 1) = u2.squaredNorm() * v2.squaredNorm();
    q.h(0, 1) = q.h(1, 0) = u1.dot(u2) * v1.dot(v2);
    q.g = Vec2(u1.dot(b_ * v1), u2.dot(b_ * v2));
    q.r = b_squared_;
    return q;
}

}  // namespace wb::planner
