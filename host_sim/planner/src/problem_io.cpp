// problem_io.cpp - named fields -> Request, Result -> JSON (see problem_io.hpp).
#include "wb/planner/problem_io.hpp"

#include <cmath>
#include <array>
#include <map>

#include "wb/planner/solver.hpp"
#include "wb/planner/stiffness.hpp"

namespace wb::planner {

namespace {

using Fields = std::map<std::string, const JsonValue*>;

// The numbers of a field: a number is a list of one.
bool numbers(const Fields& f, const std::string& name, std::size_t n_min, std::size_t n_max,
             std::vector<double>* out, std::string* error) {
    const JsonValue& v = *f.at(name);
    if (v.type == JsonValue::Type::kNumber) {
        *out = {v.number};
    } else if (v.type == JsonValue::Type::kArray) {
        *out = v.array;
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
    if (!f.count(name)) return true;
    std::vector<double> v;
    if (!numbers(f, name, 1, 2, &v, error)) return false;
    *out = v.size() == 1 ? Vec2(v[0], v[0]) : Vec2(v[0], v[1]);
    return true;
}

bool scalar_field(const Fields& f, const std::string& name, double* out, std::string* error) {
    if (!f.count(name)) return true;
    std::vector<double> v;
    if (!numbers(f, name, 1, 1, &v, error)) return false;
    *out = v[0];
    return true;
}

bool integer_field(const Fields& f, const std::string& name, double lo, double hi, double* out,
                   std::string* error) {
    if (!f.count(name)) return true;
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

bool string_field(const Fields& f, const std::string& name, std::string* out,
                  std::string* error) {
    if (!f.count(name)) return true;
    const JsonValue& v = *f.at(name);
    if (v.type != JsonValue::Type::kString) {
        *error = name + ": expected a string";
        return false;
    }
    *out = v.text;
    return true;
}

const char* const kKnownFields[] = {"rho", "mu", "kcd", "ellipse", "kqf", "kqimax", "kqimin",
                                    "l1", "l2", "qlim_urdf", "qlim", "urdf_offsets", "method",
                                    "norm", "seed", "samples", "id"};

bool build(const Fields& f, Request* r, std::string* error) {
    Problem& p = r->problem;
    SolveOptions& o = r->options;
    if (!f.count("rho")) {
        *error = "rho: required (wall line x = mu z + rho)";
        return false;
    }
    if (!scalar_field(f, "rho", &p.rho, error) || !scalar_field(f, "mu", &p.mu, error) ||
        !scalar_field(f, "l1", &p.arm.l1, error) || !scalar_field(f, "l2", &p.arm.l2, error) ||
        !vec2_field(f, "kqf", &p.k_qf, error) || !vec2_field(f, "kqimax", &p.k_qi_max, error) ||
        !vec2_field(f, "kqimin", &p.k_qi_min, error)) {
        return false;
    }
    if (f.count("kcd") == f.count("ellipse")) {
        *error = "kcd: give exactly one of kcd (k11,k12,k21,k22) or ellipse "
                 "(lambda1,lambda2,theta)";
        return false;
    }
    std::vector<double> v;
    if (f.count("kcd")) {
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
    if (f.count("urdf_offsets")) {
        if (!numbers(f, "urdf_offsets", 2, 2, &v, error)) return false;
        p.urdf.delta1 = v[0];
        p.urdf.delta2 = v[1];
    }
    if (f.count("qlim_urdf") && f.count("qlim")) {
        *error = "qlim: give qlim (paper convention) or qlim_urdf, not both";
        return false;
    }
    if (f.count("qlim_urdf")) {
        if (!numbers(f, "qlim_urdf", 4, 4, &v, error)) return false;
        if (!(v[0] <= v[1]) || !(v[2] <= v[3])) {
            *error = "qlim_urdf: expected sh_lo <= sh_hi and el_lo <= el_hi";
            return false;
        }
        paper_limits_from_urdf(Vec2(v[0], v[2]), Vec2(v[1], v[3]), p.urdf, &p.arm.q_min,
                               &p.arm.q_max);
    } else if (f.count("qlim")) {
        if (!numbers(f, "qlim", 4, 4, &v, error)) return false;
        p.arm.q_min = Vec2(v[0], v[2]);
        p.arm.q_max = Vec2(v[1], v[3]);
    }
    std::string name;
    if (!string_field(f, "method", &name, error)) return false;
    if (!name.empty() && !method_from_name(name, &o.method)) {
        *error = "method: unknown \"" + name + "\" (default, paper, reference)";
        return false;
    }
    name.clear();
    if (!string_field(f, "norm", &name, error)) return false;
    if (!name.empty() && !norm_from_name(name, &p.norm)) {
        *error = "norm: unknown \"" + name + "\" (weighted_frobenius, frobenius, congruence)";
        return false;
    }
    double d = static_cast<double>(o.seed);
    if (!integer_field(f, "seed", 0, 9007199254740992.0, &d, error)) return false;
    o.seed = static_cast<std::uint64_t>(d);
    d = o.samples;
    if (!integer_field(f, "samples", 3, 100000, &d, error)) return false;
    o.samples = static_cast<int>(d);
    if (f.count("id")) {
        const JsonValue& id = *f.at("id");
        if (id.type == JsonValue::Type::kString) {
            r->id_json = json_quote(id.text);
        } else if (id.type == JsonValue::Type::kNumber) {
            r->id_json = id.text.empty() ? std::to_string(id.number) : id.text;
        } else {
            *error = "id: expected a string or a number";
            return false;
        }
    }
    *error = validate_problem(p);
    return error->empty();
}

}  // namespace

bool request_from_fields(const FlatObject& fields, Request* out, std::string* error) {
    Fields f;
    for (const auto& kv : fields) {
        bool known = false;
        for (const char* k : kKnownFields) known = known || kv.first == k;
        if (!known) {
            *error = kv.first + ": unknown field";
            return false;
        }
        f[kv.first] = &kv.second;
    }
    *out = Request{};
    return build(f, out, error);
}

std::string result_to_json(const Request& request, const Result& r) {
    const Problem& p = request.problem;
    JsonWriter w;
    w.begin_object();
    if (!request.id_json.empty()) w.key("id").raw(request.id_json);
    w.key("status").value(status_name(r.status));
    w.key("feasible").value(r.feasible);
    w.key("fallback").value(r.fallback);
    w.key("method").value(method_name(r.method));
    w.key("norm").value(norm_name(r.norm));
    if (!r.message.empty()) w.key("message").value(r.message);
    w.key("q").array(r.q.data(), 2);
    w.key("q_urdf").array(r.q_urdf.data(), 2);
    w.key("k_qi").array(r.k_qi.data(), 2);
    w.key("k_q").array(r.k_q.data(), 2);
    w.key("cost").value(r.cost);
    w.key("residuals").begin_object();
    w.key("wall").value(r.residuals.wall);
    w.key("elbow").value(r.residuals.elbow);
    w.key("q_lower").array(r.residuals.q_lower.data(), 2);
    w.key("q_upper").array(r.residuals.q_upper.data(), 2);
    w.key("k_qi_lower").array(r.residuals.k_qi_lower.data(), 2);
    w.key("k_qi_upper").array(r.residuals.k_qi_upper.data(), 2);
    w.end_object();
    w.key("iterations").value(r.iterations);
    w.key("evaluations").value(r.evaluations);
    if (r.method == Method::kPaper) w.key("nlopt_code").value(r.nlopt_code);
    w.key("solve_time_us").value(r.solve_time_us);
    // Problem echo and geometry, for plotting (tools/plot_ellipses.py) and for the record.
    w.key("elbow").array(r.elbow.data(), 2);
    w.key("hand").array(r.hand.data(), 2);
    const double k_c[4] = {r.k_c(0, 0), r.k_c(0, 1), r.k_c(1, 0), r.k_c(1, 1)};
    const double k_cd[4] = {p.k_cd(0, 0), p.k_cd(0, 1), p.k_cd(1, 0), p.k_cd(1, 1)};
    w.key("k_c").array(k_c, 4);
    w.key("kcd").array(k_cd, 4);
    w.key("rho").value(p.rho);
    w.key("mu").value(p.mu);
    w.key("l1").value(p.arm.l1);
    w.key("l2").value(p.arm.l2);
    w.key("qlim").array(std::array<double, 4>{p.arm.q_min[0], p.arm.q_max[0], p.arm.q_min[1],
                                              p.arm.q_max[1]}.data(), 4);
    w.end_object();
    return w.str();
}

std::string error_to_json(const std::string& message, const std::string& id_json, int line) {
    JsonWriter w;
    w.begin_object();
    if (!id_json.empty()) w.key("id").raw(id_json);
    w.key("status").value("invalid_problem");
    w.key("error").value(message);
    if (line > 0) w.key("line").value(line);
    w.end_object();
    return w.str();
}

bool request_from_line(const std::string& line, Request* out, std::string* error) {
    FlatObject fields;
    return parse_flat_object(line, &fields, error) && request_from_fields(fields, out, error);
}

}  // namespace wb::planner
