// problem3_io.hpp - planner-solve's 3-D problems (problem3.hpp) as JSON objects.
//
// A --batch line (or the --problem3 option's value) with the field "normal" is a 3-D problem:
//   normal   3 numbers [-]        unit wall normal n, shoulder frame (required)
//   rho      number [m]           wall plane n . p = rho (required)
//   kcd      9 numbers (row-major) or 3 (the diagonal)  desired K_Cd [N/m] (required)
//   kqf, kqimax, kqimin  1 or 3 numbers [Nm/rad]  pitch, roll, elbow (defaults 120, 120, 1)
//   side     "right" | "left"     COMAN arm (default right: its joint limits)
//   qlim     6 numbers q1_lo,q1_hi,r_lo,r_hi,q2_lo,q2_hi  limits in arm3.hpp's convention
//   planar   true | false         the 2-D problem embedded (problem3.hpp)
//   method   "default" | "reference"
//   norm     "weighted_frobenius" | "frobenius" | "congruence"
//   id       string or number     echoed
// Unknown fields are rejected by name, as in the 2-D set.
#pragma once

#include <string>

#include "wb/planner/problem3.hpp"
#include "wb/planner/problem_io.hpp"

namespace wb::planner {

struct Request3 {
    Problem3 problem;
    SolveOptions3 options;
    Json id;
};

// True when the object is a 3-D problem (it has "normal").
bool is_problem3(const Json& fields);
// Builds and validates (validate_problem3); false with *error naming the field.
bool request3_from_fields(const Json& fields, Request3* out, std::string* error);
// The first answer number that is not finite ("cost: nan is not finite ..."), empty if none.
std::string non_finite_result3(const Result3& r);
// One JSON object (one line); line > 0 is written as "line". k_c is null where unbounded.
std::string result3_to_json(const Request3& request, const Result3& r, int line = 0);

}  // namespace wb::planner
