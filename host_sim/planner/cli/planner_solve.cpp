// planner_solve.cpp - command-line front end of the arm posture/stiffness optimisation (eq. 19).
//
// One problem from options -> one JSON object on stdout; --batch: one flat JSON problem per
// stdin line -> one JSON result per line. Exit status: 0 result(s) printed (read "status" and
// "feasible"), 1 a problem was rejected (message names the field), 2 usage error.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

#include "wb/planner/problem_io.hpp"
#include "wb/planner/solver.hpp"

using namespace wb::planner;

namespace {

const char kUsage[] = R"(usage: planner-solve --rho R (--kcd K11,K12,K21,K22 | --ellipse L1,L2,THETA) [options]
       planner-solve --batch < problems.jsonl

Arm posture and joint stiffness for a hand on the wall x = mu z + rho (Mingo Hoffman et al.,
Humanoids 2013, eq. 19). Shoulder frame: x forward, z up, metres. Angles: paper convention
(q1 upper arm from +x towards +z, q2 forearm relative); q_urdf gives [ShSag, Elbj].

  --rho R                 wall offset [m] (required)
  --mu M                  wall incline dx/dz (default 0)
  --kcd a,b,c,d           desired Cartesian stiffness K_Cd row-major [N/m], symmetric positive
  --ellipse l1,l2,theta   K_Cd from its ellipse (eq. 10): eigenvalues [N/m], axis angle [rad]
  --kqf K[,K]             passive joint stiffness [Nm/rad] (default 120)
  --kqimax K[,K]          active stiffness upper bound [Nm/rad] (default 120)
  --kqimin K[,K]          active stiffness lower bound > 0 [Nm/rad] (default 1)
  --l1 L --l2 L           upper arm / forearm lengths [m] (default 0.1806, 0.2205)
  --qlim-urdf a,b,c,d     shoulder lo,hi, elbow lo,hi in URDF angles (default COMAN 2013)
  --qlim a,b,c,d          the same in the paper convention
  --urdf-offsets d1,d2    URDF link kinks used for q_urdf (default 0.08314, 0.06808)
  --method NAME           default | paper | reference (default: default)
  --norm NAME             weighted_frobenius | frobenius | congruence (default weighted_frobenius)
  --seed N                particle-swarm seed of the paper method (default 1)
  --samples N             wall samples per interval of the default method (default 48)
  --id ID                 echoed in the output
  --batch                 read one flat JSON object per line on stdin (same field names, with
                          '_' for '-', numbers or arrays of numbers), write one result per line
  --help                  this text

Output: one JSON object: status, feasible, fallback, q, q_urdf, k_qi, k_q, cost, residuals,
iterations, evaluations, solve_time_us, method, norm, and the geometry (elbow, hand, k_c, ...).
Exit status: 0 printed a result, 1 rejected problem, 2 usage error.
)";

const char* const kStringOptions[] = {"method", "norm", "id"};
const char* const kNumberOptions[] = {"rho", "mu", "kcd", "ellipse", "kqf", "kqimax", "kqimin",
                                      "l1", "l2", "qlim_urdf", "qlim", "urdf_offsets", "seed",
                                      "samples"};

bool in(const char* const* list, std::size_t n, const std::string& s) {
    for (std::size_t i = 0; i < n; ++i) {
        if (s == list[i]) return true;
    }
    return false;
}

// "1.5,2" -> array of numbers; every item must be a complete finite number.
bool parse_number_list(const std::string& field, const std::string& text, JsonValue* out,
                       std::string* error) {
    std::vector<double> values;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = text.find(',', start);
        const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos
                                                                                 : comma - start);
        char* end = nullptr;
        const double v = item.empty() ? 0 : std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !std::isfinite(v)) {
            *error = field + ": '" + item + "' is not a finite number";
            return false;
        }
        values.push_back(v);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (values.size() == 1) {
        out->type = JsonValue::Type::kNumber;
        out->number = values[0];
        out->text = text;
    } else {
        out->type = JsonValue::Type::kArray;
        out->array = values;
    }
    return true;
}

int usage_error(const std::string& what) {
    std::cerr << "planner-solve: " << what << "\n(see planner-solve --help)\n";
    return 2;
}

int run_batch() {
    std::string line;
    int line_no = 0, rejected = 0;
    while (std::getline(std::cin, line)) {
        ++line_no;
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::string error;
        Request req;
        if (!request_from_line(line, &req, &error)) {
            std::cout << error_to_json(error, req.id_json, line_no) << '\n';
            std::cerr << "planner-solve: line " << line_no << ": " << error << '\n';
            ++rejected;
            continue;
        }
        std::cout << result_to_json(req, solve(req.problem, req.options)) << '\n';
    }
    return rejected ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
    FlatObject fields;
    bool batch = false;
    for (int i = 1; i < argc; ++i) {
        std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            std::cout << kUsage;
            return 0;
        }
        if (arg == "--batch") {
            batch = true;
            continue;
        }
        if (arg.rfind("--", 0) != 0) return usage_error("unexpected argument '" + arg + "'");
        std::string value;
        bool has_value = false;
        const std::size_t eq = arg.find('=');
        if (eq != std::string::npos) {
            value = arg.substr(eq + 1);
            arg = arg.substr(0, eq);
            has_value = true;
        }
        std::string field = arg.substr(2);
        for (char& c : field) c = c == '-' ? '_' : c;
        const bool is_string = in(kStringOptions, std::size(kStringOptions), field);
        if (!is_string && !in(kNumberOptions, std::size(kNumberOptions), field)) {
            return usage_error("unknown option '" + arg + "'");
        }
        if (!has_value) {
            if (i + 1 >= argc) return usage_error(arg + " needs a value");
            value = argv[++i];
        }
        for (const auto& kv : fields) {
            if (kv.first == field) return usage_error(arg + " given twice");
        }
        JsonValue v;
        if (is_string) {
            v.type = JsonValue::Type::kString;
            v.text = value;
        } else {
            std::string error;
            if (!parse_number_list(field, value, &v, &error)) {
                std::cerr << "planner-solve: " << error << '\n';
                return 1;
            }
        }
        fields.emplace_back(field, v);
    }
    if (batch) {
        if (!fields.empty()) return usage_error("--batch takes no problem options");
        return run_batch();
    }
    if (fields.empty()) {
        std::cerr << kUsage;
        return 2;
    }
    Request req;
    std::string error;
    if (!request_from_fields(fields, &req, &error)) {
        std::cerr << "planner-solve: " << error << '\n';
        return 1;
    }
    std::cout << result_to_json(req, solve(req.problem, req.options)) << '\n';
    return 0;
}
