// methods.hpp - the solvers of eq. 19. Each returns a complete Result (finish_result applied)
// except timing, which solver.cpp measures around the whole call.
//
//   default    1-D search along the wall (dense samples + Brent per local minimum, exact
//              feasibility boundaries) with the exact inner stiffness QP (default_method.cpp)
//   paper      seeded particle swarm for the initial guess, then NLopt SLSQP with analytic
//              gradients over (q1, q2, k_qi1, k_qi2), as in the paper (paper_method.cpp)
//   reference  the best of a dense grid over the shoulder angle (a second parametrisation of
//              the wall constraint, golden-section polish) and the default search with dense
//              samples; exact inner QP in both; the tests' and the benchmark's "global optimum"
//              (reference_method.cpp)
//
// The problem must be valid (validate_problem) and the wall reachable (wall_intervals not
// empty): solver.cpp handles the other cases before dispatching.
#pragma once

#include "wb/planner/problem.hpp"

namespace wb::planner {

Result solve_default(const Problem& p, const SolveOptions& o);
Result solve_paper(const Problem& p, const SolveOptions& o);
Result solve_reference(const Problem& p, const SolveOptions& o);

}  // namespace wb::planner
