// problem3_io.cpp - JSON fields -> Problem3, Result3 -> JSON (planner-solve's 3-D problems).
#include "wb/planner/problem3_io.hpp"

#include <cmath>
#include <set>
#include <vector>

namespace wb::planner {

namespace {

bool vec3_field(const Json& f, const std::string& name, Vec3* out, std::string* error) {
    if (!f.contains(name)) return true;
    std::vector<double> v;
    if (!field_numbers(f, name, 1, 3, &v, error)) return false;
    if (v.size() == 2) {
        *error = name + ": expected 1 or 3 numbers, got 2";
        return false;
    }
    *out = v.size() == 1 ? Vec3::Constant(v[0]) : Vec3(v[0], v[1], v[2]);
    return true;
}

Json vec_json(const double* v, int n) {
    Json a = Json::array();
    for (int i = 0; i < n; ++i) a.push_back(v[i]);
    return a;
}

}  // namespace

bool is_problem3(const Json& fields) { return fields.is_object() && fields.contains("normal"); }

bool request3_from_fields(const Json& f, Request3* out, std::string* error) {
    *out = Request3{};
    static const std::set<std::string> known = {"normal", "rho", "kcd", "kqf", "kqimax",
                                                "kqimin", "side", "qlim", "planar", "method",
                                                "norm", "id"};
    for (const auto& kv : f.items()) {
        if (!known.count(kv.key())) {
            *error = kv.key() + ": unknown field (3-D problem)";
            return false;
        }
    }
    Problem3& p = out->problem;
    if (f.contains("id")) {
        if (!f.at("id").is_string() && !f.at("id").is_number()) {
            *error = "id: expected a string or a number";
            return false;
        }
        out->id = f.at("id");
    }
    std::string side = "right";
    if (!field_string(f, "side", &side, error)) return false;
    ArmSide s;
    if (!arm_side_from_name(side, &s)) {
        *error = "side: unknown \"" + side + "\" (right, left)";
        return false;
    }
    p.arm = coman_arm3(s);
    std::vector<double> v;
    if (!field_numbers(f, "normal", 3, 3, &v, error)) return false;
    p.normal = Vec3(v[0], v[1], v[2]);
    if (!f.contains("rho")) {
        *error = "rho: required (wall plane n . p = rho)";
        return false;
    }
    if (!field_numbers(f, "rho", 1, 1, &v, error)) return false;
    p.rho = v[0];
    if (!f.contains("kcd")) {
        *error = "kcd: required (9 numbers row-major, or the 3 of the diagonal)";
        return false;
    }
    if (!field_numbers(f, "kcd", 3, 9, &v, error)) return false;
    if (v.size() == 3) {
        p.k_cd = Vec3(v[0], v[1], v[2]).asDiagonal();
    } else if (v.size() == 9) {
        for (int i = 0; i < 9; ++i) p.k_cd(i / 3, i % 3) = v[i];
    } else {
        *error = "kcd: expected 3 or 9 numbers, got " + std::to_string(v.size());
        return false;
    }
    if (!vec3_field(f, "kqf", &p.k_qf, error) || !vec3_field(f, "kqimax", &p.k_qi_max, error) ||
        !vec3_field(f, "kqimin", &p.k_qi_min, error)) {
        return false;
    }
    if (f.contains("qlim")) {
        if (!field_numbers(f, "qlim", 6, 6, &v, error)) return false;
        for (int j = 0; j < 3; ++j) p.arm.q_min[j] = v[2 * j], p.arm.q_max[j] = v[2 * j + 1];
    }
    if (f.contains("planar")) {
        if (!f.at("planar").is_boolean()) {
            *error = "planar: expected true or false";
            return false;
        }
        p.planar = f.at("planar").get<bool>();
    }
    std::string name = "default";
    if (!field_string(f, "method", &name, error)) return false;
    if (!method_from_name(name, &out->options.method) || out->options.method == Method::kPaper) {
        *error = "method: unknown \"" + name + "\" for a 3-D problem (default, reference)";
        return false;
    }
    name = norm_name(p.norm);
    if (!field_string(f, "norm", &name, error)) return false;
    if (!norm_from_name(name, &p.norm)) {
        *error = "norm: unknown \"" + name + "\"";
        return false;
    }
    *error = validate_problem3(p);
    return error->empty();
}

std::string non_finite_result3(const Result3& r) {
    const std::vector<std::pair<const char*, std::vector<double>>> answer = {
        {"q", {r.q[0], r.q[1], r.q[2]}},
        {"k_qi", {r.k_qi[0], r.k_qi[1], r.k_qi[2]}},
        {"cost", {r.cost}},
        {"residuals.wall", {r.residuals.wall}},
        {"residuals.elbow", {r.residuals.elbow}},
    };
    for (const auto& [name, v] : answer) {
        for (double x : v) {
            if (!std::isfinite(x)) {
                return std::string(name) + ": " + (std::isnan(x) ? "nan" : x > 0 ? "inf" : "-inf") +
                       " is not finite (an input is too large to compute with)";
            }
        }
    }
    return "";
}

std::string result3_to_json(const Request3& req, const Result3& r, int line) {
    Json w;
    if (!req.id.is_null()) w["id"] = req.id;
    if (line > 0) w["line"] = line;
    w["status"] = status_name(r.status);
    w["feasible"] = r.feasible;
    if (!r.message.empty()) w["message"] = r.message;
    w["q"] = vec_json(r.q.data(), 3);
    w["q_urdf"] = vec_json(r.q_urdf.data(), 3);
    w["k_qi"] = vec_json(r.k_qi.data(), 3);
    w["k_q"] = vec_json(r.k_q.data(), 3);
    w["cost"] = r.cost;
    w["residuals"] = {{"wall", r.residuals.wall},
                      {"elbow", r.residuals.elbow},
                      {"q_lower", vec_json(r.residuals.q_lower.data(), 3)},
                      {"q_upper", vec_json(r.residuals.q_upper.data(), 3)},
                      {"k_qi_lower", vec_json(r.residuals.k_qi_lower.data(), 3)},
                      {"k_qi_upper", vec_json(r.residuals.k_qi_upper.data(), 3)}};
    w["evaluations"] = r.evaluations;
    w["solve_time_us"] = r.solve_time_us;
    w["method"] = method_name(r.method);
    w["norm"] = norm_name(req.problem.norm);
    w["side"] = arm_side_name(req.problem.arm.side);
    w["planar"] = req.problem.planar;
    w["elbow"] = vec_json(r.elbow.data(), 3);
    w["hand"] = vec_json(r.hand.data(), 3);
    if (r.k_c.allFinite()) {
        Json k = Json::array();
        for (int i = 0; i < 9; ++i) k.push_back(r.k_c(i / 3, i % 3));
        w["k_c"] = k;
    } else {
        w["k_c"] = nullptr;
    }
    w["normal"] = vec_json(req.problem.normal.data(), 3);
    w["rho"] = req.problem.rho;
    return w.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace wb::planner
