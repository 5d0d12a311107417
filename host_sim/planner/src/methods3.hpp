// methods3.hpp - the solvers of eq. 19 in 3-D (private to the library; solve3 dispatches).
//   default    a coarse (q1, r) grid on both forearm-circle roots, SLSQP from its lowest
//              local minima (default_method3.cpp)
//   reference  the best of a dense (q1, r) grid and a dense grid of hand positions on the wall
//              plane (every IK branch), each polished from many local minima
//              (reference_method3.cpp): the tests' and the benchmark's optimum
#pragma once

#include "wb/planner/grid_search3.hpp"

namespace wb::planner {

Best3 solve_default3(const Problem3& p, const StiffnessSolver3& s, const SolveOptions3& o);
Best3 solve_reference3(const Problem3& p, const StiffnessSolver3& s, const SolveOptions3& o);

}  // namespace wb::planner
