// norm3.hpp - the cost norms of norm.hpp for a 3x3 Cartesian compliance (eq. 12/19 in 3-D).
//
// The same three weightings, each ||M1 C M2 - B||_F with M1, M2, B built once from K_Cd:
//   weighted_frobenius  sqrt(tr(A W A^T)), A = C K_Cd - I, W = 3 C_Cd / tr(C_Cd)
//                       (W = I for a spherical K_Cd: n/tr normalises it as norm.hpp's 2/tr does
//                       in 2-D, and on a planar problem the cost is the 2-D cost, see
//                       README "Eq. 19 in 3-D")
//   frobenius           ||C K_Cd - I||_F
//   congruence          ||K_Cd^1/2 C K_Cd^1/2 - I||_F
#pragma once

#include "wb/planner/arm3.hpp"
#include "wb/planner/norm.hpp"

namespace wb::planner {

// Squared cost in the three joint compliances: c^T H c - 2 g^T c + r.
struct CostQuadratic3 {
    Mat3 h;
    Vec3 g;
    double r = 0;
};

class CostNorm3 {
public:
    // k_cd symmetric positive definite (validate_problem3 checks it).
    CostNorm3(const Mat3& k_cd, NormKind kind);
    NormKind kind() const { return kind_; }
    double value(const Mat3& c_c) const;
    double squared(const Mat3& c_c) const;
    CostQuadratic3 quadratic(const Mat3& jacobian) const;

private:
    NormKind kind_;
    Mat3 m1_, m2_, b_;
};

// True when K is finite, symmetric to rel_tol * max|K_ij| and positive definite.
bool is_symmetric_positive_definite3(const Mat3& k, double rel_tol = 1e-9);
// Principal square root of a symmetric positive definite matrix (eigen-decomposition).
Mat3 spd_sqrt3(const Mat3& k);

}  // namespace wb::planner
