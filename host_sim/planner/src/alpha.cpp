// alpha.cpp - eq. 20-23.
#include "wb/planner/alpha.hpp"

#include <cmath>

namespace wb::planner {

namespace {

// One definition for the 2-D and the 3-D arm: the formula does not depend on the dimension.
template <class Mat, class Vec>
AlphaResult projection(const Mat& k_c, const Mat& k_cd, const Vec& dp, const AlphaParams& params) {
    AlphaResult r;
    if (!k_c.allFinite() || !k_cd.allFinite() || !dp.allFinite() ||
        !(params.alpha_min > 0 && params.alpha_min <= 1) || !(params.force_epsilon >= 0)) {
        // 1 is the value the arm already has (the optimised stiffness): never a jump.
        r.status = AlphaStatus::kInvalidInput;
        return r;
    }
    const Vec f_star = k_c * dp;  // eq. 20: force of the obtained ellipse
    const Vec f_d = k_cd * dp;    // eq. 20: force of the desired ellipse
    const double n2 = f_star.squaredNorm();
    if (!(std::sqrt(n2) > params.force_epsilon)) {
        r.status = AlphaStatus::kNoDisplacement;
        return r;
    }
    r.unclamped = f_d.dot(f_star) / n2;  // eq. 22 with eq. 23 substituted
    if (r.unclamped < params.alpha_min) {
        r.alpha = params.alpha_min;
        r.status = AlphaStatus::kClampedLow;
    } else if (r.unclamped > 1) {
        r.alpha = 1;
        r.status = AlphaStatus::kClampedHigh;
    } else {
        r.alpha = r.unclamped;
        r.status = AlphaStatus::kProjected;
    }
    return r;
}

}  // namespace

AlphaResult alpha_scaling(const Mat2& k_c, const Mat2& k_cd, const Vec2& dp,
                          const AlphaParams& params) {
    return projection(k_c, k_cd, dp, params);
}

AlphaResult alpha_scaling3(const Mat3& k_c, const Mat3& k_cd, const Vec3& dp,
                           const AlphaParams& params) {
    return projection(k_c, k_cd, dp, params);
}

}  // namespace wb::planner
