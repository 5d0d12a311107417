// solver.hpp - the planner's entry point for eq. 19: validate, pre-check reach, dispatch,
// re-check, fall back, time.
#pragma once

#include <string>

#include "wb/planner/problem.hpp"

namespace wb::planner {

// Empty when the problem is valid, else a message that starts with the offending field name
// (the names of the CLI/JSON interface: rho, mu, kcd, kqf, kqimax, kqimin, l1, l2, qlim).
std::string validate_problem(const Problem& p);

// Solves eq. 19 with the chosen method. Never throws for a valid or invalid problem: an invalid
// one returns status kInvalidProblem with the validation message. solve_time_us covers the whole
// call (steady_clock).
Result solve(const Problem& p, const SolveOptions& o = {});

}  // namespace wb::planner
