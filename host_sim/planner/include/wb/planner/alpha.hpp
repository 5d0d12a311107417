// alpha.hpp - active scaling of the stiffness ellipse after contact (Sec. III-C, eq. 20-23).
//
// Multiplying every joint stiffness by alpha multiplies K_C by alpha. For a hand displacement dp
// the scale that best matches the desired force, min_alpha ||alpha K_C dp - K_Cd dp|| (eq. 20,
// 21), is the projection of f_Cd = K_Cd dp on f_C* = K_C dp:
//   alpha = |f_Cd| / |f_C*| cos(theta) = (f_Cd . f_C*) / |f_C*|^2      (eq. 22, 23)
// bounded to [alpha_min, 1] as in the paper. A pure function, no state.
#pragma once

#include "wb/planner/arm3.hpp"

namespace wb::planner {

struct AlphaParams {
    double alpha_min = 0.1;  // the paper gives no value; 0 < alpha_min <= 1 required
    // Below this |f_C*| [N] the direction of the displacement, hence theta, is undefined
    // (dp = 0 at the equilibrium): alpha is then 1, the optimised stiffness itself.
    double force_epsilon = 1e-9;
};

enum class AlphaStatus {
    kProjected,       // eq. 22 inside the bounds
    kClampedLow,      // eq. 22 below alpha_min (also when f_Cd points against f_C*)
    kClampedHigh,     // eq. 22 above 1
    kNoDisplacement,  // |f_C*| <= force_epsilon: alpha = 1
    kInvalidInput,    // non-finite input or alpha_min outside (0, 1]: alpha = 1
};

struct AlphaResult {
    double alpha = 1;
    double unclamped = 1;  // eq. 22 before the bounds (1 when undefined)
    AlphaStatus status = AlphaStatus::kNoDisplacement;
};

// k_c: the obtained Cartesian stiffness of the optimisation (Result::k_c); k_cd: desired.
AlphaResult alpha_scaling(const Mat2& k_c, const Mat2& k_cd, const Vec2& dp,
                          const AlphaParams& params = {});
// The same projection for the three-joint arm (problem3.hpp: Result3::k_c, a 3-D dp).
AlphaResult alpha_scaling3(const Mat3& k_c, const Mat3& k_cd, const Vec3& dp,
                           const AlphaParams& params = {});

}  // namespace wb::planner
