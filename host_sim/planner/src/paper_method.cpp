// paper_method.cpp - eq. 19 solved as in the paper: particle swarm initial guess, then SLSQP.
//
// Decision variables x = [q1, q2, u1, u2] with u = k_qi / k_qimax (paper_objective.hpp): the
// stiffness is scaled to [k_qimin/k_qimax, 1] because mixing rad and Nm/rad unscaled cut SLSQP's
// global hit rate from ~96 % to ~35 % in the anchors' measurements. Gradients are analytic
// (checked against finite differences in tests/planner).
//
// NLopt 2.7.1 SLSQP can stop "successfully" on an infeasible point (#368) and may throw
// roundoff_limited with a usable point (#550): the best feasible point seen by the objective
// callback is recorded, the end point is projected exactly onto the wall, and every candidate is
// re-checked by finish_result.
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "wb/planner/feasibility.hpp"
#include "wb/planner/methods.hpp"
#include "wb/planner/paper_objective.hpp"
#include "wb/planner/pso.hpp"
#include "wb/planner/wall_geometry.hpp"

namespace wb::planner {

namespace {

constexpr double kPenalty = 1e6;  // PSO only: weight of the squared scaled constraint violation

// NLopt's view of the objective: counts evaluations and keeps the best feasible point seen,
// because NLopt 2.7.1 may end elsewhere (#368).
struct Tracker {
    explicit Tracker(const PaperObjective& o) : obj(o) {}
    const PaperObjective& obj;
    Tolerances tol;
    int evaluations = 0;
    double best_f = std::numeric_limits<double>::infinity();
    std::vector<double> best_x;

    double penalised(const std::vector<double>& x) const {
        const double h = obj.wall(x.data(), nullptr);
        const double g = std::max(0.0, obj.elbow(x.data(), nullptr));
        return obj.cost(x.data(), nullptr) + kPenalty * (h * h + g * g);
    }
};

double nlopt_objective(unsigned, const double* x, double* grad, void* data) {
    auto* t = static_cast<Tracker*>(data);
    ++t->evaluations;
    const double f = t->obj.cost(x, grad);
    const double length = t->obj.length();
    if (f < t->best_f && std::fabs(t->obj.wall(x, nullptr)) * length <= t->tol.wall &&
        t->obj.elbow(x, nullptr) * length <= t->tol.elbow) {
        t->best_f = f;
        t->best_x.assign(x, x + 4);
    }
    return f;
}

double nlopt_wall(unsigned, const double* x, double* grad, void* data) {
    return static_cast<Tracker*>(data)->obj.wall(x, grad);
}

double nlopt_elbow(unsigned, const double* x, double* grad, void* data) {
    return static_cast<Tracker*>(data)->obj.elbow(x, grad);
}

// Exact projections of an end point onto the wall (eq. 13): keep q1 and move the forearm
// (forearm-circle/wall intersection), or keep q2 and turn the whole arm about the shoulder
// (hand-circle/wall intersection). Only small moves are accepted: this removes SLSQP's
// stopping tolerance from the constraint, it does not search.
std::vector<Vec2> wall_projections(const Problem& p, const double* x) {
    constexpr double kMaxMove = 0.05;  // [rad]
    const WallLine wall = wall_line(p);
    std::vector<Vec2> out;
    for (int root : {1, -1}) {
        Vec2 q;
        if (wall_posture_for_shoulder(p, wall, x[0], root, &q) &&
            std::fabs(q[1] - x[1]) < kMaxMove) {
            out.push_back(q);
        }
    }
    const Vec2 hand = forward_kinematics(p.arm, Vec2(x[0], x[1])).hand;
    const double r2 = hand.squaredNorm() - wall.distance * wall.distance;
    if (r2 >= 0) {
        const double turn_ref = std::atan2(hand.y(), hand.x());
        for (double sign : {1.0, -1.0}) {
            const Vec2 target = wall.point(sign * std::sqrt(r2));
            const double q1 = x[0] + std::remainder(std::atan2(target.y(), target.x()) - turn_ref,
                                                    2 * 3.14159265358979323846);
            if (std::fabs(q1 - x[0]) < kMaxMove) out.emplace_back(q1, x[1]);
        }
    }
    return out;
}

}  // namespace

Result solve_paper(const Problem& p, const SolveOptions& o) {
    const PaperObjective obj(p);
    Tracker track(obj);
    const std::vector<double> lo = {p.arm.q_min[0], p.arm.q_min[1], p.k_qi_min[0] / p.k_qi_max[0],
                                    p.k_qi_min[1] / p.k_qi_max[1]};
    const std::vector<double> hi = {p.arm.q_max[0], p.arm.q_max[1], 1.0, 1.0};

    PsoOptions pso;
    pso.particles = o.swarm_size;
    pso.iterations = o.swarm_iterations;
    pso.seed = o.seed;
    const PsoResult seed =
        particle_swarm([&](const std::vector<double>& x) { return track.penalised(x); }, lo, hi,
                       pso);

    nlopt::opt opt(nlopt::LD_SLSQP, 4);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(nlopt_objective, &track);
    opt.add_equality_constraint(nlopt_wall, &track, 1e-12);
    opt.add_inequality_constraint(nlopt_elbow, &track, 1e-12);
    opt.set_xtol_rel(1e-10);
    opt.set_ftol_rel(1e-12);
    opt.set_maxeval(o.slsqp_max_evaluations);
    std::vector<double> x = seed.x;
    double fx = 0;
    int code = 0;
    try {
        code = static_cast<int>(opt.optimize(x, fx));
    } catch (const std::exception&) {
        // roundoff_limited / failure: x holds NLopt's last point, the record holds the best.
        code = static_cast<int>(opt.last_optimize_result());
    }

    // Candidates, all re-checked by finish_result: the exact wall projections of NLopt's end
    // point and of the best feasible point the callback saw (preferred: exactly on the wall),
    // else those points themselves if they pass the tolerances.
    std::vector<std::pair<Vec2, Vec2>> candidates;  // (q, k_qi)
    std::vector<std::pair<Vec2, Vec2>> unprojected;
    for (const std::vector<double>* pt : {&x, &track.best_x}) {
        if (pt->empty()) continue;
        for (const Vec2& q : wall_projections(p, pt->data())) {
            candidates.emplace_back(q, obj.stiffness(pt->data()));
        }
        unprojected.emplace_back(Vec2((*pt)[0], (*pt)[1]), obj.stiffness(pt->data()));
    }
    Result r;
    bool have = false;
    for (const auto* set : {&candidates, &unprojected}) {
        for (const auto& [q, k_qi] : *set) {
            Result c;
            finish_result(p, q, k_qi, &c);
            if (c.feasible && (!have || c.cost < r.cost)) r = c, have = true;
        }
        if (have) break;
    }
    if (!have) finish_result(p, Vec2(x[0], x[1]), obj.stiffness(x.data()), &r);
    r.method = Method::kPaper;
    r.nlopt_code = code;
    r.evaluations = seed.evaluations + track.evaluations;
    r.iterations = seed.iterations + track.evaluations;
    r.status = r.feasible ? Status::kOk : Status::kSolverInfeasible;
    if (!r.feasible) r.message = "PSO + SLSQP ended on an infeasible point (re-checked)";
    return r;
}

}  // namespace wb::planner
