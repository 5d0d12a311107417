// random_problem3.hpp - the random 3-D eq. 19 problems of the tests and the benchmark
// (planner-bench3): the COMAN arm (either side), a wall ahead turned up to 40 deg about z and
// tilted up to 20 deg, rho 0.15-0.37 m, K_Cd with eigenvalues 500-15,500 N/m along random
// axes, k_qimax 40-120 Nm/rad per joint. A seed gives the same problem set on every machine.
#pragma once

#include <cstdint>
#include <random>

#include "wb/planner/problem3.hpp"

namespace wb::planner {

Problem3 random_problem3(std::mt19937_64& rng, ArmSide side);

}  // namespace wb::planner
