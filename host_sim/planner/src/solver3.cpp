// solver3.cpp - validation, dispatch and timing of eq. 19 in 3-D.
#include <chrono>
#include <cmath>
#include <sstream>

#include "methods3.hpp"
#include "wb/planner/problem3.hpp"
#include "wb/planner/solver.hpp"

namespace wb::planner {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::string validate_problem3(const Problem3& p) {
    auto finite = [](double v) { return std::isfinite(v); };
    if (!p.normal.allFinite() || std::fabs(p.normal.norm() - 1) > 1e-9) {
        return "normal: wall normal must be a finite unit vector (|n| = 1 to 1e-9)";
    }
    if (!finite(p.rho) || p.rho <= 0) return "rho: must be a finite distance > 0 m (wall in front)";
    if (!is_symmetric_positive_definite3(p.k_cd)) {
        return "kcd: K_Cd must be finite, symmetric and positive definite (3x3)";
    }
    for (int j = 0; j < 3; ++j) {
        const std::string bad = validate_joint(p.k_qf[j], p.k_qi_max[j], p.k_qi_min[j],
                                               p.arm.q_min[j], p.arm.q_max[j]);
        if (!bad.empty()) return bad;
    }
    if (p.arm.q_max[0] - p.arm.q_min[0] >= 2 * kPi) {
        return "qlim: shoulder pitch range must be narrower than a full turn";
    }
    if (p.arm.q_min[1] < -kPi || p.arm.q_max[1] > kPi) {
        return "qlim: shoulder roll range must lie within [-pi, pi]";
    }
    if (p.arm.q_min[2] < -kPi || p.arm.q_max[2] > kPi) {
        return "qlim: elbow range must lie within [-pi, pi] (paper convention)";
    }
    if (p.planar) {
        if (p.normal.y() != 0 || !(p.normal.x() > 0)) {
            return "planar: needs the wall normal in the XZ plane (n_y = 0) facing forward (n_x > 0)";
        }
        if (p.arm.q_min[1] != 0 || p.arm.q_max[1] != 0) {
            return "planar: needs the shoulder roll pinned at 0 (qlim roll [0, 0])";
        }
    }
    return "";
}

Problem planar_problem(const Problem3& p) {
    Problem q;
    q.arm = planar_arm(p.arm);
    q.urdf = urdf_mapping(p.arm);
    // n . p = rho with n = (1, -mu) / sqrt(1 + mu^2) is x - mu z = rho sqrt(1 + mu^2).
    q.mu = -p.normal.z() / p.normal.x();
    q.rho = p.rho / p.normal.x();
    q.k_cd << p.k_cd(0, 0), p.k_cd(0, 2), p.k_cd(2, 0), p.k_cd(2, 2);
    q.k_qf = Vec2(p.k_qf[0], p.k_qf[2]);
    q.k_qi_max = Vec2(p.k_qi_max[0], p.k_qi_max[2]);
    q.k_qi_min = Vec2(p.k_qi_min[0], p.k_qi_min[2]);
    q.norm = p.norm;
    return q;
}

Result3 solve3(const Problem3& p, const SolveOptions3& o) {
    const auto start = std::chrono::steady_clock::now();
    Result3 r;
    r.method = o.method;
    const std::string invalid = validate_problem3(p);
    if (!invalid.empty()) {
        r.message = invalid;
    } else if (o.method == Method::kPaper) {
        r.message = "method: the paper method is 2-D only (default or reference in 3-D)";
    } else {
        const StiffnessSolver3 stiffness(p);
        const Best3 b = o.method == Method::kReference ? solve_reference3(p, stiffness, o)
                                                       : solve_default3(p, stiffness, o);
        r.evaluations = b.evaluations;
        const ArmModel planar = planar_arm(p.arm);
        if (p.rho > planar.l1 + planar.l2) {
            std::ostringstream m;
            m << "wall at " << p.rho << " m from the shoulder is beyond the arm's reach "
              << planar.l1 + planar.l2 << " m";
            r.status = Status::kWallUnreachable;
            r.message = m.str();
        } else if (!b.found()) {
            r.status = Status::kNoFeasiblePosture;
            r.message = "no hand-on-wall posture satisfies the joint limits (eq. 15) and the "
                        "elbow constraint (eq. 16)";
        } else {
            const Arm3Pose pose = forward_kinematics3(p.arm, b.q);
            finish_result3(p, b.q, active_stiffness3(p, stiffness.best(pose.jacobian).c), &r);
            r.status = r.feasible ? Status::kOk : Status::kSolverInfeasible;
        }
    }
    r.solve_time_us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
            .count();
    return r;
}

}  // namespace wb::planner
