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
// A --batch line is one JSON object (RFC 8259, parsed by nlohmann::json) of these fields; values
// are numbers (finite: JSON has no inf or nan, and an overflowing number is rejected), strings,
// or flat arrays of numbers. Unknown and duplicate fields are rejected by name.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "wb/planner/problem.hpp"

namespace wb::planner {

using Json = nlohmann::ordered_json;  // fields and results keep the order they are written in

struct Request {
    Problem problem;
    SolveOptions options;
    Json id;  // echoed in the result; null when absent
};

// The field set above, for front ends that take the fields as options (planner-solve).
struct FieldSpec {
    const char* name;
    bool numbers;      // a number or a list of numbers; else a string
    const char* meta;  // the value's shape, e.g. "K11,K12,K21,K22"
    const char* help;
};
const std::vector<FieldSpec>& request_fields();

// Builds and validates the request from the fields of one problem; false with *error naming the
// field on any problem.
bool request_from_fields(const Json& fields, Request* out, std::string* error);
// One --batch line as its JSON object (strict RFC 8259, a repeated field named): the error of a
// line that is not one JSON object starts with "JSON: ". Shared by the 2-D and the 3-D fields.
bool fields_from_line(const std::string& line, Json* fields, std::string* error);
// The field readers of both field sets: the numbers of a field (a number is a list of one,
// n_min..n_max of them), a string field (*out unchanged when absent). False with *error naming
// the field.
bool field_numbers(const Json& fields, const std::string& name, std::size_t n_min,
                   std::size_t n_max, std::vector<double>* out, std::string* error);
bool field_string(const Json& fields, const std::string& name, std::string* out,
                  std::string* error);

// One line of the --batch / benchmark input: the JSON object, then its fields. The error of a
// line that is not one JSON object starts with "JSON: ".
bool request_from_line(const std::string& line, Request* out, std::string* error);

// The first number of a result's answer (q, q_urdf, k_qi, k_q, cost, residuals) that is not
// finite, e.g. "cost: inf is not finite (an input is too large to compute with)"; empty when
// all are. Such a result is never written: planner-solve reports the problem as rejected.
// (k_c, the obtained Cartesian stiffness, is infinite along a straight arm: null there.)
std::string non_finite_result(const Result& result);

// One JSON object (one line) with the result and the problem data needed to plot it; line > 0
// (the --batch input line) is written as "line".
std::string result_to_json(const Request& request, const Result& result, int line = 0);

// {"id", "status": "invalid_problem", "error": message, "line"} for a rejected request.
std::string error_to_json(const std::string& message, const Json& id, int line);

}  // namespace wb::planner
