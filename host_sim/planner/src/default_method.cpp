// default_method.cpp - the fast solver of eq. 19: one free posture parameter, exact stiffness.
//
// Eq. 13 leaves one degree of freedom of the posture (t, position of the hand along the wall,
// per elbow branch) and the stiffness half is an exact box QP (posture_cost.hpp). So eq. 19
// reduces to minimising a continuous function V(t) over a few intervals, with eq. 15 (shoulder)
// and eq. 16 cutting pieces out of them. V is sampled densely (clustered at the stretched-arm
// ends, where the posture changes fastest) and at the closed-form points where eq. 15/16 switch
// (wall_critical_points), so no feasible piece is missed; every sampled local minimum is refined
// with Brent's method inside its neighbouring samples, and every feasibility transition is
// located exactly (bisection) and searched up to, because constrained optima sit there.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "wb/planner/feasibility.hpp"
#include "wb/planner/line_search.hpp"
#include "wb/planner/methods.hpp"
#include "wb/planner/posture_cost.hpp"
#include "wb/planner/wall_geometry.hpp"

namespace wb::planner {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

struct Search {
    const Problem& p;
    const WallLine wall;
    const CostNorm norm;
    const ComplianceBox box;
    const ShoulderRange shoulder;
    int evaluations = 0;
    int iterations = 0;

    // Best posture so far.
    double best_cost = kInf;
    Vec2 best_q = Vec2::Zero();
    Vec2 best_c = Vec2::Zero();

    explicit Search(const Problem& problem)
        : p(problem), wall(wall_line(problem)), norm(problem.k_cd, problem.norm),
          box(compliance_box(problem)), shoulder(problem.arm) {}

    // Sampling coordinate u in [0, 1] -> t. At the max-reach ends of an interval (stretched
    // arm) the posture moves like sqrt(t_end - t), so a shoulder-limit or elbow sliver there can
    // be thinner than a uniform t step; s(u) has zero slope at those ends, which makes the
    // samples uniform in the joint angles instead.
    static double wall_t(const WallInterval& in, double u) {
        return in.t_lo + (in.t_hi - in.t_lo) * shape(in, u);
    }
    static double shape(const WallInterval& in, double u) {
        const bool lo_outer = in.t_lo < 0, hi_outer = in.t_hi > 0;  // |t| = t_out at that end
        if (lo_outer && hi_outer) return 0.5 * (1 - std::cos(kPi * u));
        if (lo_outer) return 1 - std::cos(0.5 * kPi * u);
        return std::sin(0.5 * kPi * u);
    }
    // Inverse of wall_t (for the critical points).
    static double wall_u(const WallInterval& in, double t) {
        const double s = std::clamp((t - in.t_lo) / (in.t_hi - in.t_lo), 0.0, 1.0);
        const bool lo_outer = in.t_lo < 0, hi_outer = in.t_hi > 0;
        if (lo_outer && hi_outer) return std::acos(1 - 2 * s) / kPi;
        if (lo_outer) return 2 / kPi * std::acos(1 - s);
        return 2 / kPi * std::asin(s);
    }

    bool admissible(const WallInterval& in, double u) {
        WallPose pose;
        return wall_pose(p, wall, in, wall_t(in, u), &pose) &&
               wall_pose_admissible(p, shoulder, pose);
    }

    // V(u): squared cost of the best stiffness at the hand-on-wall posture t(u), +inf if the
    // posture violates eq. 15/16. Records the best point seen.
    double value(const WallInterval& in, double u) {
        ++evaluations;
        WallPose pose;
        if (!wall_pose(p, wall, in, wall_t(in, u), &pose) ||
            !wall_pose_admissible(p, shoulder, pose)) {
            return kInf;
        }
        // Jacobian columns straight from the points (arm2r.hpp): no trigonometry needed.
        Mat2 jac;
        jac.col(0) = Vec2(-pose.hand.y(), pose.hand.x());
        jac.col(1) = Vec2(-(pose.hand - pose.elbow).y(), (pose.hand - pose.elbow).x());
        const PostureStiffness s = best_stiffness(norm, jac, box);
        if (s.cost_sq < best_cost) {
            best_cost = s.cost_sq;
            best_q = wall_pose_angles(p, in, pose);
            best_c = s.c;
        }
        return s.cost_sq;
    }

    void search_interval(const WallInterval& in, int samples,
                         const std::vector<double>& critical) {
        // Uniform samples in u, plus every critical point inside the interval and the midpoint
        // of every piece between consecutive critical points: feasibility is constant on each
        // piece, so every feasible piece, however thin, gets a sample.
        const int uniform = std::max(3, samples);
        std::vector<double> u, cuts = {0.0, 1.0};
        for (int i = 0; i < uniform; ++i) u.push_back(i / (uniform - 1.0));
        for (double t : critical) {
            if (t > in.t_lo && t < in.t_hi) cuts.push_back(wall_u(in, t));
        }
        std::sort(cuts.begin(), cuts.end());
        for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
            u.push_back(cuts[k]);
            u.push_back(0.5 * (cuts[k] + cuts[k + 1]));
        }
        std::sort(u.begin(), u.end());
        u.erase(std::unique(u.begin(), u.end()), u.end());
        const int n = static_cast<int>(u.size());
        std::vector<double> f(n);
        for (int i = 0; i < n; ++i) f[i] = value(in, u[i]);
        constexpr double kTol = 1e-10;  // in u; t and the angles follow to ~1e-10 rad
        auto ok = [&](double x) { return admissible(in, x); };
        for (int i = 0; i < n; ++i) {
            if (!std::isfinite(f[i])) continue;
            // Bracket around sample i. An infeasible neighbour is always replaced by the exact
            // feasibility boundary and searched up to it: constrained optima sit there, and
            // the cost can drop steeply just before it. A feasible neighbour joins the bracket
            // only when sample i is a local minimum of the samples.
            const bool local_min =
                (i == 0 || !(f[i - 1] < f[i])) && (i == n - 1 || !(f[i + 1] < f[i]));
            double a = u[i], b = u[i];
            if (i > 0) {
                if (!std::isfinite(f[i - 1])) {
                    a = bisect_boundary(ok, u[i], u[i - 1], kTol, &evaluations);
                } else if (local_min) {
                    a = u[i - 1];
                }
            }
            if (i < n - 1) {
                if (!std::isfinite(f[i + 1])) {
                    b = bisect_boundary(ok, u[i], u[i + 1], kTol, &evaluations);
                } else if (local_min) {
                    b = u[i + 1];
                }
            }
            if (b > a) {
                if (a != u[i]) value(in, a);
                if (b != u[i]) value(in, b);
                const LineMinimum m =
                    brent_minimize([&](double x) { return value(in, x); }, a, b, kTol);
                iterations += m.iterations;
            }
        }
    }
};

}  // namespace

Result solve_default(const Problem& p, const SolveOptions& o) {
    Search s(p);
    // Samples in proportion to interval length (the longest gets o.samples): the short
    // intervals are the slivers of the hyper-extension side (|q2| <= 0.15 rad on COMAN), where
    // V varies little; 9 samples still bracket their minima.
    const std::vector<WallInterval> intervals = wall_intervals(p, s.wall);
    const std::vector<double> critical = wall_critical_points(p, s.wall);
    double longest = 0;
    for (const WallInterval& in : intervals) longest = std::max(longest, in.t_hi - in.t_lo);
    for (const WallInterval& in : intervals) {
        const double share = longest > 0 ? (in.t_hi - in.t_lo) / longest : 1.0;
        s.search_interval(in, std::max(9, static_cast<int>(std::ceil(o.samples * share))),
                          critical);
    }
    Result r;
    r.method = Method::kDefault;
    r.evaluations = s.evaluations;
    r.iterations = s.iterations;
    if (!std::isfinite(s.best_cost)) {
        r.status = Status::kNoFeasiblePosture;
        r.message = "no hand-on-wall posture satisfies the joint limits (eq. 15) and the elbow "
                    "constraint (eq. 16)";
        return r;
    }
    finish_result(p, s.best_q, active_stiffness(p, s.best_c), &r);
    r.status = r.feasible ? Status::kOk : Status::kSolverInfeasible;
    return r;
}

}  // namespace wb::planner
