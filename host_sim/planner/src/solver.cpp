// solver.cpp - validation, reach pre-check, dispatch, fallback and timing around the methods.
#include "wb/planner/solver.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "wb/planner/fallback.hpp"
#include "wb/planner/methods.hpp"
#include "wb/planner/stiffness.hpp"
#include "wb/planner/wall_geometry.hpp"

namespace wb::planner {

const char* method_name(Method m) {
    switch (m) {
        case Method::kDefault: return "default";
        case Method::kPaper: return "paper";
        case Method::kReference: return "reference";
    }
    return "unknown";
}

bool method_from_name(const std::string& name, Method* m) {
    for (Method k : {Method::kDefault, Method::kPaper, Method::kReference}) {
        if (name == method_name(k)) {
            *m = k;
            return true;
        }
    }
    return false;
}

const char* status_name(Status s) {
    switch (s) {
        case Status::kOk: return "ok";
        case Status::kWallUnreachable: return "wall_unreachable";
        case Status::kNoFeasiblePosture: return "no_feasible_posture";
        case Status::kSolverInfeasible: return "solver_infeasible";
        case Status::kInvalidProblem: return "invalid_problem";
    }
    return "unknown";
}

std::string validate_joint(double k_qf, double k_qi_max, double k_qi_min, double q_min,
                           double q_max) {
    auto finite = [](double v) { return std::isfinite(v); };
    if (!finite(k_qf) || k_qf <= 0) return "kqf: passive stiffness must be > 0";
    if (!finite(k_qi_max) || k_qi_max <= 0) return "kqimax: must be > 0";
    if (!finite(k_qi_min) || k_qi_min <= 0) {
        return "kqimin: must be > 0 (k_qi = 0 makes the compliance infinite)";
    }
    if (k_qi_min > k_qi_max) return "kqimin: must be <= kqimax";
    if (!finite(q_min) || !finite(q_max) || q_min > q_max) {
        return "qlim: joint limits must be finite with lower <= upper";
    }
    return "";
}

std::string validate_problem(const Problem& p) {
    auto finite = [](double v) { return std::isfinite(v); };
    if (!finite(p.rho) || p.rho <= 0) return "rho: must be a finite distance > 0 m (wall in front)";
    if (!finite(p.mu)) return "mu: must be finite";
    if (!finite(p.arm.l1) || p.arm.l1 <= 0) return "l1: must be > 0 m";
    if (!finite(p.arm.l2) || p.arm.l2 <= 0) return "l2: must be > 0 m";
    if (!is_symmetric_positive_definite(p.k_cd)) {
        return "kcd: K_Cd must be finite, symmetric and positive definite";
    }
    for (int j = 0; j < 2; ++j) {
        const std::string bad = validate_joint(p.k_qf[j], p.k_qi_max[j], p.k_qi_min[j],
                                               p.arm.q_min[j], p.arm.q_max[j]);
        if (!bad.empty()) return bad;
    }
    if (p.arm.q_max[0] - p.arm.q_min[0] >= 2 * 3.14159265358979323846) {
        return "qlim: shoulder range must be narrower than a full turn";
    }
    if (p.arm.q_min[1] < -3.14159265358979323846 || p.arm.q_max[1] > 3.14159265358979323846) {
        return "qlim: elbow range must lie within [-pi, pi] (paper convention)";
    }
    return "";
}

namespace {

Result dispatch(const Problem& p, const SolveOptions& o) {
    Result r;
    r.method = o.method;
    r.norm = p.norm;
    const std::string invalid = validate_problem(p);
    if (!invalid.empty()) {
        r.status = Status::kInvalidProblem;
        r.message = invalid;
        return r;
    }
    if (wall_intervals(p, wall_line(p)).empty()) {
        std::ostringstream m;
        m << "wall at " << p.rho / std::sqrt(1 + p.mu * p.mu)
          << " m from the shoulder is beyond the reach allowed by the elbow limits";
        r.status = Status::kWallUnreachable;
        r.message = m.str();
        fallback_posture(p, &r);
        return r;
    }
    switch (o.method) {
        case Method::kDefault: r = solve_default(p, o); break;
        case Method::kPaper: r = solve_paper(p, o); break;
        case Method::kReference: r = solve_reference(p, o); break;
    }
    if (r.status == Status::kNoFeasiblePosture) {
        const std::string why = r.message;
        fallback_posture(p, &r);
        if (r.feasible) {
            // The fallback's own search met the wall: the sampled search missed a sliver.
            r.status = Status::kOk;
            r.message = "feasible point found only by the fallback search";
        } else {
            r.message = why;
        }
    }
    return r;
}

}  // namespace

Result solve(const Problem& p, const SolveOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    Result r = dispatch(p, o);
    const auto end = std::chrono::steady_clock::now();
    r.solve_time_us = std::chrono::duration<double, std::micro>(end - start).count();
    return r;
}

}  // namespace wb::planner
