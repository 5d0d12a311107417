// problem_io.cpp - named fields -> Request, Result -> JSON (see problem_io.hpp).
#include "wb/planner/problem_io.hpp"

#include <array>
#include <cmath>
#include <set>
#include <tuple>

#include "wb/planner/solver.hpp"
#include "wb/planner/stiffness.hpp"

namespace wb::planner {

namespace {

using Fields = Json;  // one object of the field set

// The numbers of a field: a number is a list of one.
bool numbers(const Fields& f, const std::string& name, std::size_t n_min, std::size_t n_max,
             std::vector<double>* out, std::string* error) {
    const Json& v = f.at(name);
    out->clear();
    if (v.is_number()) {
        out->push_back(v.get<double>());
    } else if (v.is_array()) {
        for (const Json& x : v) {
            if (!x.is_number()) {
                *error = name + ": expected a number or an array of numbers";
                return false;
            }
            out->push_back(x.get<double>());
        }
    } else {
        *error = name + ": expected a number or an array of numbers";
        return false;
    }
    if (out->size() < n_min || out->size() > n_max) {
        *error = name + ": expected " + std::to_string(n_min) +
                 (n_max != n_min ? " or " + std::to_string(n_max) : std::string()) +
                 " number(s), got " + std::to_string(out->size());
        return false;
    }
    return true;
}

bool vec2_field(const Fields& f, const std::string& name, Vec2* out, std::string* error) {
    if (!f.contains(name)) return true;
    std::vector<double> v;
    if (!numbers(f, name, 1, 2, &v, error)) return false;
    *out = v.size() == 1 ? Vec2(v[0], v[0]) : Vec2(v[0], v[1]);
    return true;
}

bool scalar_field(const Fields& f, const std::string& name, double* out, std::string* error) {
    if (!f.contains(name)) return true;
    std::vector<double> v;
    if (!numbers(f, name, 1, 1, &v, error)) return false;
    *out = v[0];
    return true;
}

bool integer_field(const Fields& f, const std::string& name, double lo, double hi, double* out,
                   std::string* error) {
    if (!f.contains(name)) return true;
    double v = 0;
    if (!scalar_field(f, name, &v, error)) return false;
    if (v != std::floor(v) || v < lo || v > hi) {
        *error = name + ": expected an integer in [" + std::to_string(static_cast<long long>(lo)) +
                 ", " + std::to_string(static_cast<long long>(hi)) + "]";
        return false;
    }
    *out = v;
    return true;
}

// A string field: *out unchanged when absent; present means a name to look up, even when empty.
bool string_field(const Fields& f, const std::string& name, std::string* out,
                  std::string* error) {
    if (!f.contains(name)) return true;
    const Json& v = f.at(name);
    if (!v.is_string()) {
        *error = name + ": expected a string";
        return false;
    }
    *out = v.get<std::string>();
    return true;
}

bool build(const Fields& f, Request* r, std::string* error) {
    Problem& p = r->problem;
    SolveOptions& o = r->options;
    if (f.contains("id")) {
        const Json& id = f.at("id");
        if (!id.is_string() && !id.is_number()) {
            *error = "id: expected a string or a number";
            return false;
        }
        try {
            (void)id.dump();  // a string from the command line may not be UTF-8
        } catch (const Json::type_error&) {
            *error = "id: not valid UTF-8";
            return false;
        }
        r->id = id;
    }
    if (!f.contains("rho")) {
        *error = "rho: required (wall line x = mu z + rho)";
        return false;
    }
    if (!scalar_field(f, "rho", &p.rho, error) || !scalar_field(f, "mu", &p.mu, error) ||
        !scalar_field(f, "l1", &p.arm.l1, error) || !scalar_field(f, "l2", &p.arm.l2, error) ||
        !vec2_field(f, "kqf", &p.k_qf, error) || !vec2_field(f, "kqimax", &p.k_qi_max, error) ||
        !vec2_field(f, "kqimin", &p.k_qi_min, error)) {
        return false;
    }
    if (f.contains("kcd") == f.contains("ellipse")) {
        *error = "kcd: give exactly one of kcd (k11,k12,k21,k22) or ellipse "
                 "(lambda1,lambda2,theta)";
        return false;
    }
    std::vector<double> v;
    if (f.contains("kcd")) {
        if (!numbers(f, "kcd", 4, 4, &v, error)) return false;
        p.k_cd << v[0], v[1], v[2], v[3];
    } else {
        if (!numbers(f, "ellipse", 3, 3, &v, error)) return false;
        if (!(v[0] > 0) || !(v[1] > 0) || !std::isfinite(v[0] + v[1] + v[2])) {
            *error = "ellipse: lambda1 and lambda2 must be finite and > 0";
            return false;
        }
        p.k_cd = stiffness_from_ellipse(v[0], v[1], v[2]);
    }
    if (f.contains("urdf_offsets")) {
        if (!numbers(f, "urdf_offsets", 2, 2, &v, error)) return false;
        p.urdf.delta1 = v[0];
        p.urdf.delta2 = v[1];
    }
    if (f.contains("qlim_urdf") && f.contains("qlim")) {
        *error = "qlim: give qlim (paper convention) or qlim_urdf, not both";
        return false;
    }
    if (f.contains("qlim_urdf")) {
        if (!numbers(f, "qlim_urdf", 4, 4, &v, error)) return false;
        if (!(v[0] <= v[1]) || !(v[2] <= v[3])) {
            *error = "qlim_urdf: expected sh_lo <= sh_hi and el_lo <= el_hi";
            return false;
        }
        paper_limits_from_urdf(Vec2(v[0], v[2]), Vec2(v[1], v[3]), p.urdf, &p.arm.q_min,
                               &p.arm.q_max);
    } else if (f.contains("qlim")) {
        if (!numbers(f, "qlim", 4, 4, &v, error)) return false;
        p.arm.q_min = Vec2(v[0], v[2]);
        p.arm.q_max = Vec2(v[1], v[3]);
    }
    std::string name = method_name(o.method);
    if (!string_field(f, "method", &name, error)) return false;
    if (!method_from_name(name, &o.method)) {
        *error = "method: unknown \"" + name + "\" (default, paper, reference)";
        return false;
    }
    name = norm_name(p.norm);
    if (!string_field(f, "norm", &name, error)) return false;
    if (!norm_from_name(name, &p.norm)) {
        *error = "norm: unknown \"" + name + "\" (weighted_frobenius, frobenius, congruence)";
        return false;
    }
    double d = static_cast<double>(o.seed);
    if (!integer_field(f, "seed", 0, 9007199254740992.0, &d, error)) return false;
    o.seed = static_cast<std::uint64_t>(d);
    d = o.samples;
    if (!integer_field(f, "samples", 3, 100000, &d, error)) return false;
    o.samples = static_cast<int>(d);
    *error = validate_problem(p);
    return error->empty();
}

// "[json.exception.parse_error.101] parse error at ..." -> "JSON: parse error at ...".
std::string json_error(const Json::exception& e) {
    const std::string what = e.what();
    const std::size_t close = what.find("] ");
    return "JSON: " + (close == std::string::npos ? what : what.substr(close + 2));
}

}  // namespace

const std::vector<FieldSpec>& request_fields() {
    static const std::vector<FieldSpec> fields = {
        {"rho", true, "R", "wall offset [m] (required)"},
        {"mu", true, "M", "wall incline dx/dz (default 0)"},
        {"kcd", true, "K11,K12,K21,K22",
         "desired Cartesian stiffness K_Cd row-major [N/m], symmetric positive definite"},
        {"ellipse", true, "L1,L2,THETA",
         "K_Cd from its ellipse (eq. 10): eigenvalues [N/m], axis angle [rad]"},
        {"kqf", true, "K[,K]", "passive joint stiffness [Nm/rad] (default 120)"},
        {"kqimax", true, "K[,K]", "active stiffness upper bound [Nm/rad] (default 120)"},
        {"kqimin", true, "K[,K]", "active stiffness lower bound > 0 [Nm/rad] (default 1)"},
        {"l1", true, "L", "upper arm length [m] (default 0.1806)"},
        {"l2", true, "L", "forearm length [m] (default 0.2205)"},
        {"qlim_urdf", true, "A,B,C,D",
         "shoulder lo,hi, elbow lo,hi in URDF angles [rad] (default COMAN 2013)"},
        {"qlim", true, "A,B,C,D", "the same in the paper convention"},
        {"urdf_offsets", true, "D1,D2",
         "URDF link kinks used for q_urdf [rad] (default 0.08314, 0.06808)"},
        {"method", false, "NAME", "default | paper | reference (default: default)"},
        {"norm", false, "NAME",
         "weighted_frobenius | frobenius | congruence (default weighted_frobenius)"},
        {"seed", true, "N", "particle-swarm seed of the paper method (default 1)"},
        {"samples", true, "N", "wall samples per interval of the default method (default 48)"},
        {"id", false, "ID", "echoed in the output"},
    };
    return fields;
}

bool request_from_fields(const Json& fields, Request* out, std::string* error) {
    *out = Request{};
    if (!fields.is_object()) {
        *error = std::string("JSON: expected an object, got ") + fields.type_name();
        return false;
    }
    for (const auto& kv : fields.items()) {
        bool known = false;
        for (const FieldSpec& k : request_fields()) known = known || kv.key() == k.name;
        if (!known) {
            *error = kv.key() + ": unknown field";
            return false;
        }
    }
    return build(fields, out, error);
}

bool fields_from_line(const std::string& line, Json* fields, std::string* error) {
    if (line.find_first_not_of(" \t\r\n") == std::string::npos) {
        *error = "JSON: blank line; expected one JSON object per line";
        return false;
    }
    // nlohmann keeps the last of two equal keys: the callback sees every key of the top-level
    // object (depth 1) as it is read, so a repeated one is named.
    std::set<std::string> keys;
    std::string duplicate;
    const Json::parser_callback_t check = [&](int depth, Json::parse_event_t event,
                                              Json& parsed) {
        if (event == Json::parse_event_t::key && depth == 1 &&
            !keys.insert(parsed.get<std::string>()).second && duplicate.empty()) {
            duplicate = parsed.get<std::string>();
        }
        return true;
    };
    try {
        *fields = Json::parse(line, check);
    } catch (const Json::exception& e) {
        *error = json_error(e);
        return false;
    }
    if (!duplicate.empty()) {
        *error = duplicate + ": duplicate field";
        return false;
    }
    return true;
}

bool field_numbers(const Json& fields, const std::string& name, std::size_t n_min,
                   std::size_t n_max, std::vector<double>* out, std::string* error) {
    return numbers(fields, name, n_min, n_max, out, error);
}

bool field_string(const Json& fields, const std::string& name, std::string* out,
                  std::string* error) {
    return string_field(fields, name, out, error);
}

bool request_from_line(const std::string& line, Request* out, std::string* error) {
    *out = Request{};
    Json fields;
    return fields_from_line(line, &fields, error) && request_from_fields(fields, out, error);
}

std::string non_finite_result(const Result& r) {
    // Not k_c: the obtained Cartesian stiffness is unbounded along a straight arm (the
    // fallback posture of an unreachable wall), written as null there; it is echoed for plots.
    const std::vector<std::tuple<const char*, const double*, int>> answer = {
        {"q", r.q.data(), 2},
        {"q_urdf", r.q_urdf.data(), 2},
        {"k_qi", r.k_qi.data(), 2},
        {"k_q", r.k_q.data(), 2},
        {"cost", &r.cost, 1},
        {"residuals.wall", &r.residuals.wall, 1},
        {"residuals.elbow", &r.residuals.elbow, 1},
        {"residuals.q_lower", r.residuals.q_lower.data(), 2},
        {"residuals.q_upper", r.residuals.q_upper.data(), 2},
        {"residuals.k_qi_lower", r.residuals.k_qi_lower.data(), 2},
        {"residuals.k_qi_upper", r.residuals.k_qi_upper.data(), 2},
        {"solve_time_us", &r.solve_time_us, 1},
    };
    for (const auto& [name, v, n] : answer) {
        for (int i = 0; i < n; ++i) {
            if (std::isfinite(v[i])) continue;
            return std::string(name) + ": " + (std::isnan(v[i]) ? "nan" : v[i] > 0 ? "inf" : "-inf") +
                   " is not finite (an input is too large to compute with)";
        }
    }
    return "";
}

std::string result_to_json(const Request& request, const Result& r, int line) {
    const Problem& p = request.problem;
    auto pair = [](const Vec2& v) { return Json::array({v[0], v[1]}); };
    Json w;
    if (!request.id.is_null()) w["id"] = request.id;
    if (line > 0) w["line"] = line;
    w["status"] = status_name(r.status);
    w["feasible"] = r.feasible;
    w["fallback"] = r.fallback;
    w["method"] = method_name(r.method);
    w["norm"] = norm_name(r.norm);
    if (!r.message.empty()) w["message"] = r.message;
    w["q"] = pair(r.q);
    w["q_urdf"] = pair(r.q_urdf);
    w["k_qi"] = pair(r.k_qi);
    w["k_q"] = pair(r.k_q);
    w["cost"] = r.cost;
    Json& res = w["residuals"];
    res["wall"] = r.residuals.wall;
    res["elbow"] = r.residuals.elbow;
    res["q_lower"] = pair(r.residuals.q_lower);
    res["q_upper"] = pair(r.residuals.q_upper);
    res["k_qi_lower"] = pair(r.residuals.k_qi_lower);
    res["k_qi_upper"] = pair(r.residuals.k_qi_upper);
    w["iterations"] = r.iterations;
    w["evaluations"] = r.evaluations;
    if (r.method == Method::kPaper) w["nlopt_code"] = r.nlopt_code;
    w["solve_time_us"] = r.solve_time_us;
    // Problem echo and geometry, for plotting (tools/plot_ellipses.py) and for the record.
    w["elbow"] = pair(r.elbow);
    w["hand"] = pair(r.hand);
    w["k_c"] = {r.k_c(0, 0), r.k_c(0, 1), r.k_c(1, 0), r.k_c(1, 1)};
    w["kcd"] = {p.k_cd(0, 0), p.k_cd(0, 1), p.k_cd(1, 0), p.k_cd(1, 1)};
    w["rho"] = p.rho;
    w["mu"] = p.mu;
    w["l1"] = p.arm.l1;
    w["l2"] = p.arm.l2;
    w["qlim"] = {p.arm.q_min[0], p.arm.q_max[0], p.arm.q_min[1], p.arm.q_max[1]};
    return w.dump();
}

std::string error_to_json(const std::string& message, const Json& id, int line) {
    Json w;
    if (!id.is_null()) w["id"] = id;
    if (line > 0) w["line"] = line;
    w["status"] = "invalid_problem";
    w["error"] = message;
    // A message may quote input bytes (a CLI value); never write invalid UTF-8.
    return w.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace wb::planner
