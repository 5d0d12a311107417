// norm.hpp - the cost ||C_C K_Cd - I|| of eq. 12/19 and the weightings it can be measured in.
//
// Every supported norm has the form  cost(C) = || M1 C M2 - B ||_F  with constant 2x2 matrices
// built once from K_Cd, so the cost is the Frobenius norm of an affine function of C:
//
//   weighted_frobenius (default)  ||A||_W = sqrt(tr(A W A^T)),  A = C K_Cd - I,
//                                 W = 2 C_Cd / tr(C_Cd)  (the desired compliance, normalised so
//                                 that W = I for a circular K_Cd)
//                                 = sqrt(s) ||K_Cd^1/2 (C - C_Cd)||_F,  s = 2 / tr(C_Cd)
//   frobenius                     ||C K_Cd - I||_F                   (unweighted, for comparison)
//   congruence                    ||K_Cd^1/2 C K_Cd^1/2 - I||_F      (symmetric alternative)
//
// README.md gives the reasons for the default. Because C_C is linear in the joint compliances
// (eq. 9 with 1/k = 1/k_qf + 1/k_qi), the squared cost is a convex quadratic in them.
#pragma once

#include <string>

#include "wb/planner/arm2r.hpp"

namespace wb::planner {

enum class NormKind { kWeightedFrobenius, kFrobenius, kCongruence };

const char* norm_name(NormKind kind);
bool norm_from_name(const std::string& name, NormKind* kind);

// Squared cost as a function of the joint compliances c at a fixed posture:
//   cost^2(c) = c^T H c - 2 g^T c + r.
struct CostQuadratic {
    Mat2 h;
    Vec2 g;
    double r = 0;
};

class CostNorm {
public:
    // k_cd must be symmetric positive definite (checked by the caller, see solver.hpp).
    CostNorm(const Mat2& k_cd, NormKind kind);

    NormKind kind() const { return kind_; }
    double value(const Mat2& c_c) const;
    double squared(const Mat2& c_c) const;
    // d(cost^2)/dC_C as a symmetric matrix: d cost^2 = sum_ij G_ij dC_ij for symmetric dC.
    Mat2 gradient_of_squared(const Mat2& c_c) const;
    // H, g, r for C_C = c1 j1 j1^T + c2 j2 j2^T (j = Jacobian columns).
    CostQuadratic quadratic(const Vec2& j1, const Vec2& j2) const;

private:
    NormKind kind_;
    Mat2 m1_, m2_, b_;
    double b_squared_;
};

}  // namespace wb::planner
