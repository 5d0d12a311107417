// problem_io.hpp - the planner-solve interface: named fields -> problem, result -> JSON.
//
// The CLI options and the --batch JSON lines share one field set and one builder, so a problem
// is validated identically both ways and error messages name the same field:
//   rho            number [m]                    wall line x = mu z + rho (required)
//   mu             number [-]                    wall incline (default 0)
//   kcd            4 numbers k11,k12,k21,k22     desired K_Cd [N/m] (or ellipse, exactly one)
//   ellipse        3 numbers lambda1,lambda2,theta  eq. 10 [N/m, N/m, rad]
//   kqf            1 or 2 numbers                passive stiffness [Nm/rad] (default 120)
//   kqimax         1 or 2 numbers                active upper bound (default 120)
//   kqimin         1 or 2 numbers                active lower bound (default 1)
//   l1, l2         number [m]                    arm lengths (default COMAN 2013)
//   qlim_urdf      4 numbers sh_lo,sh_hi,el_lo,el_hi  URDF joint limits [rad]
//   qlim           4 numbers q1_lo,q1_hi,q2_lo,q2_hi  paper-convention limits (or qlim_urdf)
//   urdf_offsets   2 numbers delta1,delta2       URDF link kinks (default COMAN 2013)
//   method         "default" | "paper" | "reference"
//   norm           "weighted_frobenius" | "frobenius" | "congruence"
//   seed           integer >= 0                  PSO seed (paper method)
//   samples        integer >= 3                  wall samples per interval (default method)
//   id             string or number              echoed in the result
#pragma once

#include <string>

#include "wb/planner/json.hpp"
#include "wb/planner/problem.hpp"

namespace wb::planner {

struct Request {
    Problem problem;
    SolveOptions options;
    std::string id_json;  // serialised id value, empty when absent
};

// Builds and validates the request; false with *error naming the field on any problem.
bool request_from_fields(const FlatObject& fields, Request* out, std::string* error);
// One line of the --batch / benchmark input: the flat JSON object, then its fields.
bool request_from_line(const std::string& line, Request* out, std::string* error);

// One JSON object (one line) with the result and the problem data needed to plot it.
std::string result_to_json(const Request& request, const Result& result);

// {"error": message, ...} line for a rejected request.
std::string error_to_json(const std::string& message, const std::string& id_json, int line);

}  // namespace wb::planner
