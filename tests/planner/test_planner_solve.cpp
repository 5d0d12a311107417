// test_planner_solve.cpp - eq. 19 end to end: the paper's Fig. 4a, a Fig. 4b consistency
// check, active constraints (elbow eq. 16, joint limits eq. 15, stiffness eq. 18), the
// unreachable / infeasible fallbacks, default vs paper vs reference, and the paper method's
// analytic gradients.
#include <cmath>
#include <cstdio>

#include "check.hpp"
#include "wb/planner/feasibility.hpp"
#include "wb/planner/paper_objective.hpp"
#include "wb/planner/posture_cost.hpp"
#include "wb/planner/pso.hpp"
#include "wb/planner/solver.hpp"
#include "wb/planner/stiffness.hpp"
#include "wb/planner/wall_geometry.hpp"

using namespace wb::planner;

namespace {

// The paper's experiment (Sec. IV, Fig. 4a): COMAN arm, wall 0.30 m in front, vertical,
// K_Cd = diag(0.2, 1.0) 1e4 N/m, K_qf = 120 Nm/rad, K_qimax = 120 Nm/rad.
Problem fig4a() {
    Problem p;
    p.rho = 0.30;
    p.mu = 0.0;
    p.k_cd = Vec2(0.2e4, 1.0e4).asDiagonal();
    p.k_qf = Vec2(120, 120);
    p.k_qi_max = Vec2(120, 120);
    return p;
}

Result run(const Problem& p, Method m, int reference_grid = 20000) {
    SolveOptions o;
    o.method = m;
    o.reference_grid = reference_grid;
    return solve(p, o);
}

void print(const char* what, const Result& r) {
    std::printf("  %-28s %-10s %-20s q=[%.4f, %.4f] q_urdf=[%.4f, %.4f] k_qi=[%.2f, %.2f] "
                "cost=%.9g wall=%.1e elbow=%.2e t=%.0fus\n",
                what, method_name(r.method), status_name(r.status), r.q[0], r.q[1], r.q_urdf[0],
                r.q_urdf[1], r.k_qi[0], r.k_qi[1], r.cost, r.residuals.wall, r.residuals.elbow,
                r.solve_time_us);
}

bool same_optimum(const Result& a, const Result& ref, double rel) {
    const bool ok = a.feasible && ref.feasible && a.cost <= ref.cost * (1 + rel) + 1e-12;
    if (!ok) {
        print("mismatch:", a);
        print("reference:", ref);
    }
    return ok;
}

// ---- Fig. 4a ---------------------------------------------------------------------------

void fig4a_default_reproduces_paper() {
    const Result r = run(fig4a(), Method::kDefault);
    print("Fig. 4a (paper: -0.67, 1.44)", r);
    CHECK(r.status == Status::kOk && r.feasible && !r.fallback);
    // Paper: K_qi = diag(120, 120): the desired ellipse is far stiffer than the arm can be, so
    // both active stiffnesses sit on the upper bound of eq. 18.
    CHECK_NEAR(r.k_qi[0], 120, 1e-9);
    CHECK_NEAR(r.k_qi[1], 120, 1e-9);
    CHECK_NEAR(r.k_q[0], 60, 1e-9);  // eq. 17
    // Paper: q_fin = [-0.67, 1.44] (two decimals; our norm choice is a reconstruction).
    CHECK_NEAR(r.q[0], -0.67, 0.1);
    CHECK_NEAR(r.q[1], 1.44, 0.1);
    CHECK_NEAR(r.residuals.wall, 0, 1e-12);
    CHECK(r.residuals.elbow < 0);  // wall beyond the upper arm: eq. 16 inactive (paper, Sec. III-B)
    // The same posture in URDF angles: shoulder forward (negative), elbow flexed (negative).
    CHECK_NEAR(r.q_urdf[0], -3.14159265358979 / 2 + UrdfMapping{}.delta1 - r.q[0], 1e-12);
    CHECK(r.q_urdf[0] < 0 && r.q_urdf[1] < 0);
    CHECK(same_optimum(r, run(fig4a(), Method::kReference), 1e-9));
}

void fig4a_paper_method_agrees() {
    const Result d = run(fig4a(), Method::kDefault);
    const Result p = run(fig4a(), Method::kPaper);
    print("Fig. 4a", p);
    CHECK(p.status == Status::kOk && p.feasible);
    CHECK_NEAR(p.k_qi[0], 120, 1e-6);
    CHECK_NEAR(p.k_qi[1], 120, 1e-6);
    CHECK_NEAR(p.q[0], d.q[0], 5e-3);
    CHECK_NEAR(p.q[1], d.q[1], 5e-3);
    // SLSQP stops within its tolerance of the constraint, so it may be a hair below the exact
    // feasible optimum: compare both ways at 1e-6 relative.
    CHECK_NEAR(p.cost, d.cost, 1e-6 * d.cost);
    CHECK(std::fabs(p.residuals.wall) <= Tolerances{}.wall);
}

void fig4a_norm_choice() {
    // The reason for the default norm (README.md): of the weightings tried, the compliance-
    // weighted trace norm is the one that lands on the paper's posture.
    Problem p = fig4a();
    const Result w = run(p, Method::kDefault);
    p.norm = NormKind::kFrobenius;
    const Result f = run(p, Method::kDefault);
    p.norm = NormKind::kCongruence;
    const Result c = run(p, Method::kDefault);
    print("Fig. 4a, weighted_frobenius", w);
    print("Fig. 4a, frobenius", f);
    print("Fig. 4a, congruence", c);
    auto dist = [](const Result& r) { return std::hypot(r.q[0] + 0.67, r.q[1] - 1.44); };
    CHECK(dist(w) < 0.05);
    CHECK(dist(w) < dist(f));
    CHECK(dist(c) > 0.1);
}

// ---- Fig. 4b ---------------------------------------------------------------------------

void fig4b_consistency_only() {
    // The paper gives Fig. 4b's answer (q = [-0.87, 1.4], K_qi = diag(75.96, 96.68), "an
    // ellipse orthogonal to the wall is achieved") but not its K_Cd (nor its wall: that posture
    // puts the hand at x = 0.3067 m in our model, not 0.30), and we found no K_Cd that
    // reproduces it (README.md). What can be checked: with the wall through the paper's hand
    // position and K_Cd set to the ellipse that posture and stiffness produce, the solver
    // recovers q and K_qi. This tests well-posedness and the interior-stiffness path; it is NOT
    // a reproduction of Fig. 4b.
    Problem p = fig4a();
    const Vec2 q_b(-0.87, 1.4);
    p.rho = forward_kinematics(p.arm, q_b).hand.x();
    CHECK_NEAR(p.rho, 0.3067, 1e-4);
    const Vec2 k_qi(75.96, 96.68);
    const Vec2 k_q(series_stiffness(120, k_qi[0]), series_stiffness(120, k_qi[1]));
    p.k_cd = cartesian_compliance(forward_kinematics(p.arm, q_b).jacobian, k_q.cwiseInverse())
                 .inverse();
    // The constructed ellipse is indeed "orthogonal to the wall": its stiff axis within 10 deg
    // of the wall normal x.
    const double axis = 0.5 * std::atan2(2 * p.k_cd(0, 1), p.k_cd(0, 0) - p.k_cd(1, 1));
    CHECK(std::fabs(axis) < 10 * 3.14159265358979 / 180 && p.k_cd(0, 0) > p.k_cd(1, 1));
    for (Method m : {Method::kDefault, Method::kPaper}) {
        const Result r = run(p, m);
        print("Fig. 4b-consistent K_Cd", r);
        CHECK(r.feasible);
        CHECK_LE(r.cost, 1e-4);
        CHECK_NEAR(r.q[0], -0.87, 1e-3);
        CHECK_NEAR(r.q[1], 1.4, 1e-3);
        CHECK_NEAR(r.k_qi[0], 75.96, 0.1);
        CHECK_NEAR(r.k_qi[1], 96.68, 0.1);
    }
}

// ---- active constraints ----------------------------------------------------------------

void elbow_constraint_active_near_wall() {
    // Wall nearer than the upper arm (rho < l1): eq. 16 binds at the optimum.
    Problem p;
    p.rho = 0.15;
    p.mu = 0.12;
    p.k_cd = stiffness_from_ellipse(4286, 735, 1.39);
    const Result r = run(p, Method::kDefault);
    print("elbow constraint active", r);
    CHECK(r.feasible);
    CHECK(r.residuals.elbow <= Tolerances{}.elbow && r.residuals.elbow > -1e-8);
    CHECK(same_optimum(r, run(p, Method::kReference), 1e-6));
    // Binding: along the hand-on-wall family (shoulder moved by 1 mrad, same elbow branch) the
    // neighbour that keeps the elbow behind the wall is worse, the one through the wall better.
    const CostNorm norm(p.k_cd, p.norm);
    const ComplianceBox box = compliance_box(p);
    int checked = 0;
    for (double dq1 : {-1e-3, 1e-3}) {
        for (int root : {1, -1}) {
            Vec2 q;
            if (!wall_posture_for_shoulder(p, wall_line(p), r.q[0] + dq1, root, &q)) continue;
            if (std::fabs(q[1] - r.q[1]) > 0.05) continue;  // the other intersection
            const double cost =
                std::sqrt(best_stiffness(norm, forward_kinematics(p.arm, q).jacobian, box).cost_sq);
            const bool through = wall_function(p, forward_kinematics(p.arm, q).elbow) > 0;
            if (through) {
                CHECK(cost < r.cost);
            } else {
                CHECK(cost >= r.cost);
            }
            ++checked;
        }
    }
    CHECK(checked == 2);
    // The paper method must return a feasible point; here its PSO seed leads SLSQP to another
    // local minimum (the benchmark measures how often that happens), so no cost check.
    const Result pp = run(p, Method::kPaper);
    print("elbow constraint active", pp);
    CHECK(pp.feasible && pp.residuals.elbow <= Tolerances{}.elbow);
    CHECK(pp.cost >= r.cost * (1 - 1e-6));
}

void joint_limits_active() {
    // Shoulder limit (eq. 15) moved to q1 <= -0.8 (paper convention): Fig. 4a's optimum
    // (q1 ~ -0.63) is cut off and the answer sits on the limit.
    Problem p = fig4a();
    p.arm.q_max[0] = -0.8;
    for (Method m : {Method::kDefault, Method::kPaper}) {
        const Result r = run(p, m);
        print("shoulder limit q1 <= -0.8", r);
        CHECK(r.feasible);
        CHECK_NEAR(r.q[0], -0.8, 1e-6);
        CHECK(r.residuals.q_upper[0] >= -Tolerances{}.joint);
    }
    CHECK(same_optimum(run(p, Method::kDefault), run(p, Method::kReference), 1e-6));
    // Near wall: the elbow folds to its URDF limit (Elbj = -2.3562).
    Problem n = fig4a();
    n.rho = 0.12;
    const Result r = run(n, Method::kDefault);
    print("near wall, elbow limit", r);
    CHECK(r.feasible);
    CHECK_NEAR(r.q_urdf[1], -2.3562, 1e-9);
    CHECK(same_optimum(r, run(n, Method::kReference), 1e-6));
}

void stiffness_interior_and_lower_bound() {
    // A soft desired ellipse: an active stiffness leaves the bounds (interior optimum).
    Problem p = fig4a();
    p.k_cd = Vec2(500, 500).asDiagonal();
    Result r = run(p, Method::kDefault);
    print("soft K_Cd (500 N/m)", r);
    CHECK(r.feasible && r.k_qi[1] < 120 - 1 && r.k_qi[1] > 1 + 1);
    CHECK(same_optimum(r, run(p, Method::kReference), 1e-6));
    CHECK_NEAR(run(p, Method::kPaper).cost, r.cost, 1e-6 * r.cost);
    // A very soft one with a high lower bound: eq. 18's lower bound binds.
    p.k_cd = Vec2(50, 50).asDiagonal();
    p.k_qi_min = Vec2(40, 40);
    r = run(p, Method::kDefault);
    print("very soft K_Cd, kqimin 40", r);
    CHECK(r.feasible);
    CHECK_NEAR(r.k_qi.minCoeff(), 40, 1e-9);
    CHECK(same_optimum(r, run(p, Method::kReference), 1e-6));
}

// ---- infeasible problems and the fallback ----------------------------------------------

void wall_too_far_falls_back() {
    Problem p = fig4a();
    p.rho = 0.45;  // > l1 + l2 = 0.4011 m
    for (Method m : {Method::kDefault, Method::kPaper}) {
        const Result r = run(p, m);
        print("wall too far (0.45 m)", r);
        CHECK(r.status == Status::kWallUnreachable && !r.feasible && r.fallback);
        // The fallback reaches straight at the wall: gap = reach - rho.
        CHECK_NEAR(r.residuals.wall, p.arm.l1 + p.arm.l2 - p.rho, 1e-6);
        CHECK_NEAR(r.q[0], 0, 1e-3);
        CHECK_NEAR(r.q[1], 0, 1e-3);
        CHECK(r.residuals.elbow <= 0);
        CHECK(r.k_qi.minCoeff() >= p.k_qi_min.minCoeff() && r.k_qi.maxCoeff() <= 120);
    }
    // Inclined far wall: the arm points along the wall normal (1, -mu).
    p.rho = 0.50;
    p.mu = 0.5;
    const Result r = run(p, Method::kDefault);
    CHECK(r.status == Status::kWallUnreachable);
    CHECK_NEAR(r.q[0], std::atan2(-0.5, 1.0), 1e-3);
}

void overhanging_wall_outside_joint_range() {
    // A steep overhang (mu = 2) with the shoulder restricted to URDF [-1.6, 0.5] rad: every
    // elbow position is through the wall, nothing satisfies eq. 15 + 16.
    Problem p = fig4a();
    p.rho = 0.12;
    p.mu = 2.0;
    paper_limits_from_urdf(Vec2(-1.6, -2.3562), Vec2(0.5, 0.0), UrdfMapping{}, &p.arm.q_min,
                           &p.arm.q_max);
    for (Method m : {Method::kDefault, Method::kReference}) {
        const Result r = run(p, m, 4000);
        print("overhang mu=2, short shoulder", r);
        CHECK(r.status == Status::kNoFeasiblePosture && !r.feasible && r.fallback);
        CHECK(r.residuals.q_lower.minCoeff() >= 0 && r.residuals.q_upper.minCoeff() >= 0);
    }
    // Same wall, full COMAN range: reachable and feasible.
    p.arm = coman_arm();
    CHECK(run(p, Method::kDefault).status == Status::kOk);
}

void invalid_problem_is_reported() {
    Problem p = fig4a();
    p.k_cd << 1000, 2000, 2000, 1000;  // indefinite
    Result r = solve(p);
    CHECK(r.status == Status::kInvalidProblem && !r.feasible);
    CHECK(r.message.rfind("kcd:", 0) == 0);
    p = fig4a();
    p.k_qi_min = Vec2(0, 0);
    CHECK(solve(p).message.rfind("kqimin:", 0) == 0);
}

// ---- re-check and determinism ----------------------------------------------------------

void recheck_flags_infeasible_points() {
    const Problem p = fig4a();
    const Result good = run(p, Method::kDefault);
    Result r;
    finish_result(p, good.q + Vec2(1e-3, 0), good.k_qi, &r);  // hand 0.1 mm off the wall
    CHECK(!r.feasible && std::fabs(r.residuals.wall) > 1e-6);
    finish_result(p, good.q, Vec2(121, 120), &r);  // above K_qimax
    CHECK(!r.feasible && r.residuals.k_qi_upper[0] < 0);
    finish_result(p, Vec2(p.arm.q_max[0] + 1e-6, 0.5), good.k_qi, &r);
    CHECK(!r.feasible);
    finish_result(p, good.q, good.k_qi, &r);
    CHECK(r.feasible);
}

void paper_method_is_deterministic() {
    const Result a = run(fig4a(), Method::kPaper), b = run(fig4a(), Method::kPaper);
    CHECK(a.q == b.q && a.k_qi == b.k_qi && a.evaluations == b.evaluations);
}

void paper_gradients_match_finite_differences() {
    SplitMix64 g(99);
    auto u = [&](double lo, double hi) { return lo + (hi - lo) * g.uniform(); };
    for (NormKind kind : {NormKind::kWeightedFrobenius, NormKind::kFrobenius,
                          NormKind::kCongruence}) {
        for (int i = 0; i < 20; ++i) {
            Problem p = fig4a();
            p.norm = kind;
            p.mu = u(-0.3, 0.3);
            p.k_cd = stiffness_from_ellipse(u(500, 20000), u(500, 20000), u(0, 3.14));
            const PaperObjective obj(p);
            const double x[4] = {u(-2, 1), u(0.1, 2), u(0.05, 1), u(0.05, 1)};
            double grad[3][4];
            obj.cost(x, grad[0]);
            obj.wall(x, grad[1]);
            obj.elbow(x, grad[2]);
            for (int k = 0; k < 4; ++k) {
                double xp[4], xm[4];
                for (int j = 0; j < 4; ++j) xp[j] = xm[j] = x[j];
                const double h = 1e-6;
                xp[k] += h;
                xm[k] -= h;
                const double fd[3] = {(obj.cost(xp, nullptr) - obj.cost(xm, nullptr)) / (2 * h),
                                      (obj.wall(xp, nullptr) - obj.wall(xm, nullptr)) / (2 * h),
                                      (obj.elbow(xp, nullptr) - obj.elbow(xm, nullptr)) / (2 * h)};
                for (int f = 0; f < 3; ++f) {
                    CHECK_NEAR(grad[f][k], fd[f], 1e-5 * (1 + std::fabs(fd[f])));
                }
            }
        }
    }
}

// ---- random problems: default vs reference ---------------------------------------------

void random_problems_default_is_optimal() {
    // The benchmark's distribution (tools/bench_planner.py runs 1,000 of them in Release);
    // here 40, with a coarser reference grid to keep the sanitised build quick.
    SplitMix64 g(2013);
    auto u = [&](double lo, double hi) { return lo + (hi - lo) * g.uniform(); };
    int optimal = 0, n = 40;
    for (int i = 0; i < n; ++i) {
        Problem p;
        p.rho = u(0.20, 0.38);
        p.mu = u(-0.3, 0.3);
        p.k_cd = stiffness_from_ellipse(std::exp(u(std::log(500), std::log(20000))),
                                        std::exp(u(std::log(500), std::log(20000))), u(0, 3.14159));
        const Result d = run(p, Method::kDefault);
        const Result ref = run(p, Method::kReference, 5000);
        CHECK(d.feasible && ref.feasible);
        if (d.cost <= ref.cost * (1 + 1e-6)) {
            ++optimal;
        } else {
            print("not optimal", d);
            print("reference", ref);
        }
    }
    std::printf("  default optimal on %d/%d random problems\n", optimal, n);
    CHECK(optimal == n);
}

}  // namespace

int main() {
    RUN(fig4a_default_reproduces_paper);
    RUN(fig4a_paper_method_agrees);
    RUN(fig4a_norm_choice);
    RUN(fig4b_consistency_only);
    RUN(elbow_constraint_active_near_wall);
    RUN(joint_limits_active);
    RUN(stiffness_interior_and_lower_bound);
    RUN(wall_too_far_falls_back);
    RUN(overhanging_wall_outside_joint_range);
    RUN(invalid_problem_is_reported);
    RUN(recheck_flags_infeasible_points);
    RUN(paper_method_is_deterministic);
    RUN(paper_gradients_match_finite_differences);
    RUN(random_problems_default_is_optimal);
    return check::summary("planner_solve");
}
