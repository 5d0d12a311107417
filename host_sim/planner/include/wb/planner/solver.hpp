// solver.hpp - the planner's entry point for eq. 19: validate, pre-check reach, dispatch,
// re-check, fall back, time.
#pragma once

#include <string>

#include "wb/planner/problem.hpp"

namespace wb::planner {

// Empty when the problem is valid, else a message that starts with the offending field name
// (the names of the CLI/JSON interface: rho, mu, kcd, kqf, kqimax, kqimin, l1, l2, qlim).
std::string validate_problem(const Problem& p);
// One joint's eq. 17/18 stiffness data and eq. 15 limits (kqf, kqimax, kqimin, qlim), shared
// with the 3-D problem's validation (problem3.hpp).
std::string validate_joint(double k_qf, double k_qi_max, double k_qi_min, double q_min,
                           double q_max);

// Solves eq. 19 with the chosen method. Never throws for a valid or invalid problem: an invalid
// one returns status kInvalidProblem with the validation message. solve_time_us covers the whole
// call (steady_clock).
Result solve(const Problem& p, const SolveOptions& o = {});

}  // namespace wb::planner
