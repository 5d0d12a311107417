// polish3.cpp - SLSQP on the posture with the exact inner stiffness QP.
#include "wb/planner/polish3.hpp"

#include <cmath>
#include <nlopt.hpp>
#include <vector>

namespace wb::planner {

namespace {

struct Context {
    const Problem3& p;
    const StiffnessSolver3& stiffness;
    int evaluations = 0;
    double value(const Vec3& q) {
        ++evaluations;
        return stiffness.best(forward_kinematics3(p.arm, q).jacobian).cost_sq;
    }
};

double objective(unsigned, const double* x, double* grad, void* data) {
    auto* c = static_cast<Context*>(data);
    const Vec3 q(x[0], x[1], x[2]);
    if (grad) {
        constexpr double kStep = 1e-7;  // [rad]: rounding ~1e-9 relative, truncation ~1e-14
        for (int j = 0; j < 3; ++j) {
            Vec3 a = q, b = q;
            a[j] += kStep, b[j] -= kStep;
            grad[j] = (c->value(a) - c->value(b)) / (2 * kStep);
        }
    }
    return c->value(q);
}

double wall(unsigned, const double* x, double* grad, void* data) {
    auto* c = static_cast<Context*>(data);
    const Arm3Pose pose = forward_kinematics3(c->p.arm, Vec3(x[0], x[1], x[2]));
    if (grad) {
        const Eigen::RowVector3d g = c->p.normal.transpose() * pose.jacobian;
        for (int j = 0; j < 3; ++j) grad[j] = g[j];
    }
    return c->p.normal.dot(pose.hand) - c->p.rho;
}

double elbow(unsigned, const double* x, double* grad, void* data) {
    auto* c = static_cast<Context*>(data);
    const Vec3 q(x[0], x[1], x[2]);
    const Arm3Pose pose = forward_kinematics3(c->p.arm, q);
    if (grad) {
        const Eigen::RowVector3d g =
            c->p.normal.transpose() * elbow_jacobian3(c->p.arm, q, pose.elbow);
        for (int j = 0; j < 3; ++j) grad[j] = g[j];
    }
    return c->p.normal.dot(pose.elbow) - c->p.rho;
}

}  // namespace

Polished3 polish_posture3(const Problem3& p, const StiffnessSolver3& stiffness, const Vec3& start,
                          double start_cost_sq, double xtol_rel, int max_evaluations) {
    Context ctx{p, stiffness};
    Polished3 best{start, start_cost_sq, 0};
    nlopt::opt opt(nlopt::LD_SLSQP, 3);
    opt.set_lower_bounds({p.arm.q_min[0], p.arm.q_min[1], p.arm.q_min[2]});
    opt.set_upper_bounds({p.arm.q_max[0], p.arm.q_max[1], p.arm.q_max[2]});
    opt.set_min_objective(objective, &ctx);
    opt.add_equality_constraint(wall, &ctx, 1e-12);
    opt.add_inequality_constraint(elbow, &ctx, 1e-12);
    opt.set_xtol_rel(xtol_rel);
    opt.set_ftol_rel(1e-15);
    opt.set_maxeval(max_evaluations);
    std::vector<double> x = {start[0], start[1], start[2]};
    double fx = 0;
    try {
        opt.optimize(x, fx);
    } catch (const std::exception&) {
        // roundoff-limited or failed: x is NLopt's last point, re-checked below like any other.
    }
    // Exactly onto the wall: keep (q1, r), the forearm-circle root nearest SLSQP's q2.
    for (int root : {1, -1}) {
        Vec3 q;
        if (!wall_posture3(p, x[0], x[1], root, &q) || std::fabs(q[2] - x[2]) > 0.05 ||
            !posture_admissible3(p, q)) {
            continue;
        }
        const double v = ctx.value(q);
        if (v < best.cost_sq) best.q = q, best.cost_sq = v;
    }
    best.evaluations = ctx.evaluations;
    return best;
}

}  // namespace wb::planner
