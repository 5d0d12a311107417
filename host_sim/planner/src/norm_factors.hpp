// norm_factors.hpp - M1, M2, B of cost(C) = ||M1 C M2 - B||_F (norm.hpp, norm3.hpp), one
// definition for the 2x2 and the 3x3 compliance (private to the library).
#pragma once

#include <cmath>

#include "wb/planner/norm.hpp"

namespace wb::planner {

// k symmetric positive definite; sqrt_spd its principal square root.
template <class Mat, class SqrtFn>
void norm_factors(const Mat& k_cd, NormKind kind, SqrtFn sqrt_spd, Mat* m1, Mat* m2, Mat* b) {
    const Mat k = 0.5 * (k_cd + k_cd.transpose());
    const Mat identity = Mat::Identity();
    switch (kind) {
        case NormKind::kWeightedFrobenius: {
            // tr(A W A^T) with A = C K - I and W = s C_d equals s tr((C - C_d) K (C - C_d)),
            // i.e. ||sqrt(s) K^1/2 (C - C_d)||_F^2: M1 = sqrt(s) K^1/2, M2 = I,
            // B = sqrt(s) K^1/2 C_d = sqrt(s) K^-1/2; s = n / tr(C_d) makes W = I for an
            // isotropic K_Cd (n = 2 or 3).
            const Mat c_d = k.inverse();
            const double root_s = std::sqrt(double(Mat::RowsAtCompileTime) / c_d.trace());
            const Mat k_half = sqrt_spd(k);
            *m1 = root_s * k_half;
            *m2 = identity;
            *b = root_s * k_half.inverse();
            break;
        }
        case NormKind::kFrobenius:
            *m1 = identity;
            *m2 = k;
            *b = identity;
            break;
        case NormKind::kCongruence: {
            const Mat k_half = sqrt_spd(k);
            *m1 = k_half;
            *m2 = k_half;
            *b = identity;
            break;
        }
    }
}

}  // namespace wb::planner
