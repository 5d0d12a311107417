// paper_objective.hpp - eq. 19 as a smooth 4-variable NLP, with analytic gradients.
//
// x = [q1, q2, u1, u2], u = k_qi / k_qimax (scaled stiffness, see paper_method.cpp).
//   f(x) = cost^2                           (squared so that it is smooth at a perfect match)
//   h(x) = (T_x,ee - mu T_z,ee - rho) / L   eq. 13, = 0
//   g(x) = (T_x,el - mu T_z,el - rho) / L   eq. 16, <= 0
// with L = l1 + l2 so that NLopt's constraint tolerances are relative to the arm.
#pragma once

#include "wb/planner/norm.hpp"
#include "wb/planner/problem.hpp"

namespace wb::planner {

class PaperObjective {
public:
    explicit PaperObjective(const Problem& p);

    Vec2 stiffness(const double* x) const;   // k_qi from u
    double cost(const double* x, double* grad) const;   // grad: 4 values or null
    double wall(const double* x, double* grad) const;
    double elbow(const double* x, double* grad) const;
    double length() const { return length_; }

private:
    const Problem& p_;
    CostNorm norm_;
    double length_;
};

}  // namespace wb::planner
