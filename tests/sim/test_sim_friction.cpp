// test_sim_friction.cpp - the friction fixed point (contact.hpp) where it does not converge: a
// minimal contact scene, one free body on the floor on two small spheres, sliding, the leading
// sphere below and ahead of the centre of mass (its friction's moment presses it into the floor:
// the friction loads its normal force), the trailing one unloaded by it. The two points' bounds
// are coupled through the one body, and the per-point secant of use_solved_normals, each point's
// slope taken from pairs where both bounds moved, oscillates: after kMaxFrictionSolves solves a
// point is still outside its pyramid (as the hands and a foot of the COMAN trial pushed 160 N on
// the right shoulder at 2.77-2.80 s; host_sim/sim/README.md "Friction"). The step is taken as
// Simulator::Impl::world_step takes it (dWorldStep, the body restored before every re-solve), and
// must end with every point inside its pyramid and with the forces it reports being the forces
// that moved the body. Also: points on two walls at once, each in its own wall's pyramid.
#include <cmath>
#include <cstdio>
#include <ode/ode.h>

#include "check.hpp"
#include "wb/sim/contact.hpp"

using namespace wb::sim;

namespace {

constexpr double kStep = 0.001, kMass = 10, kInertia = 0.002, kRadius = 0.02, kDepth = 0.0003;

struct Scene {
    Eigen::Vector3d lead, trail;  // the spheres' centres from the centre of mass [m]
    Eigen::Vector3d v0;           // the body's velocity at the step's start [m/s]
};

struct Result {
    int fixed_point_solves = 0;     // solves of the fixed point (the loop of world_step)
    bool fixed_point_converged = false;
    int fixed_point_violations = 0;  // points outside after them
    int lowered_solves = 0;          // solves of lower_to_admissible
    ContactForces forces;
    int outside = 0;                 // points outside, from the feedback, checked here
    double momentum_error = 0;       // |m dv - h (f + m g)|, |I dw - h t| [N s], [N m s]
    double impulse = 0;              // |h f|, the scale of the above
};

// The free body of every scene: kMass, inertia kInertia about each axis.
dBodyID test_body(dWorldID w) {
    dBodyID b = dBodyCreate(w);
    dMass m;
    dMassSetZero(&m);
    m.mass = kMass;
    m.I[0] = m.I[5] = m.I[10] = kInertia;
    dBodySetMass(b, &m);
    return b;
}

Result step(const Scene& sc, bool lower) {
    Result res;
    dWorldID w = dWorldCreate();
    dWorldSetGravity(w, 0, 0, -9.81);
    {
        ContactConfig cc;
        ContactModel cm(w, cc, {}, Eigen::Vector3d::Zero(), kStep);  // the floor only
        dBodyID b = test_body(w);
        const Eigen::Vector3d x0(0, 0, -sc.lead.z() + kRadius - kDepth);
        cm.add_sphere("lead", Part::RightFoot, b, Eigen::Isometry3d::Identity(), sc.lead, kRadius);
        cm.add_sphere("trail", Part::LeftFoot, b, Eigen::Isometry3d::Identity(), sc.trail, kRadius);
        auto restore = [&] {
            dBodySetPosition(b, x0.x(), x0.y(), x0.z());
            const dQuaternion q = {1, 0, 0, 0};
            dBodySetQuaternion(b, q);
            dBodySetLinearVel(b, sc.v0.x(), sc.v0.y(), sc.v0.z());
            dBodySetAngularVel(b, 0, 0, 0);
        };
        restore();
        cm.collide();
        CHECK(cm.num_points() == 2);
        for (int solve = 1;; ++solve) {
            dWorldStep(w, kStep);
            res.fixed_point_solves = solve;
            res.fixed_point_converged = cm.friction_converged();
            if (res.fixed_point_converged || solve == kMaxFrictionSolves) break;
            restore();
            cm.use_solved_normals();
        }
        res.fixed_point_violations = cm.forces().friction_violations;
        if (lower) {
            res.lowered_solves = cm.lower_to_admissible([&] {
                restore();
                dWorldStep(w, kStep);
            });
        }
        res.forces = cm.forces();
        // Every point from its own feedback: inside |f.t1|, |f.t2| <= mu f.n (the tolerance of
        // contact.cpp, 0.1% + 1 uN).
        Eigen::Vector3d f = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < cm.num_points(); ++i) {
            const ContactModel::PointRow pr = cm.point_row(i);
            const dJointFeedback& fb = cm.point_feedback(i);
            const Eigen::Vector3d fi(fb.f1[0], fb.f1[1], fb.f1[2]);
            const double cap = pr.mu * std::max(fi.dot(pr.n), 0.0);
            const double ft = std::max(std::fabs(fi.dot(pr.t1)), std::fabs(fi.dot(pr.t2)));
            if (ft > cap + 1e-6 + 1e-3 * cap) ++res.outside;
            std::printf("    point %zu: bound %.6g, mu f.n %.6g, max |f.t| %.6g\n", i, pr.bound,
                        cap, ft);
            f += fi;
            t += Eigen::Vector3d(fb.t1[0], fb.t1[1], fb.t1[2]);
        }
        // The forces reported are the ones applied: the body's momentum change over the step.
        const dReal* v = dBodyGetLinearVel(b);
        const dReal* om = dBodyGetAngularVel(b);
        const Eigen::Vector3d dp = kMass * (Eigen::Vector3d(v[0], v[1], v[2]) - sc.v0);
        const Eigen::Vector3d dl = kInertia * Eigen::Vector3d(om[0], om[1], om[2]);
        const Eigen::Vector3d gravity(0, 0, -9.81 * kMass);
        res.momentum_error = std::max((dp - kStep * (f + gravity)).norm(), (dl - kStep * t).norm());
        res.impulse = kStep * f.norm();
        CHECK((res.forces.floor[0] + res.forces.floor[1] - f).norm() == 0.0);
    }
    dWorldDestroy(w);
    return res;
}

void print(const char* what, const Result& r) {
    std::printf("  %s: fixed point %d solves (%s, %d outside), lowered %d solves; after: %d "
                "outside (forces(): %d), momentum error %.3g of impulse %.3g N s\n",
                what, r.fixed_point_solves, r.fixed_point_converged ? "converged" : "not converged",
                r.fixed_point_violations, r.lowered_solves, r.outside,
                r.forces.friction_violations, r.momentum_error, r.impulse);
}

void check_admissible(const Result& r) {
    // The scene reproduces the failure: the fixed point stops at its cap with a point outside.
    CHECK(r.fixed_point_solves == kMaxFrictionSolves);
    CHECK(!r.fixed_point_converged);
    CHECK(r.fixed_point_violations >= 1);
    // The step ends admissible, within the lowering's bound on its solves, and says so.
    CHECK(r.outside == 0);
    CHECK(r.forces.friction_violations == 0);
    CHECK(r.lowered_solves >= 1);
    CHECK_LE(r.lowered_solves, ContactModel::kProjections + 2);
    CHECK(r.forces.friction_lowered == r.lowered_solves);
    CHECK(r.forces.friction_redos == kMaxFrictionSolves - 1 + r.lowered_solves);
    // The reported contact forces moved the body (ODE's own velocity update, to round-off).
    CHECK_LE(r.momentum_error, 1e-12 + 1e-9 * r.impulse);
}

// Both points slide; the per-point secants oscillate around the coupled fixed point: the leading
// point ends 2.6% outside (bound 47.1 N, mu f.n 46.0 N measured before the lowering).
void coupled_points_oscillate() {
    const Scene sc{{0.05, 0.025, -0.04}, {-0.1, 0, -0.04}, {0.05, 0.025, 0}};
    const Result r = step(sc, true);
    print("coupled points", r);
    check_admissible(r);
}

// The trailing point nearly unloaded (mu f.n ~ 0.01 N): its bound, taken from a normal force that
// the next solve halves, ends outside.
void vanishing_normal() {
    const Scene sc{{0.05, 0.05, -0.05}, {-0.1, -0.1, -0.05}, {0.5, 0.25, 0}};
    const Result r = step(sc, true);
    print("vanishing normal", r);
    check_admissible(r);
}

// Without the lowering the same steps end outside (what the simulator reported before).
void without_lowering_outside() {
    const Result r = step({{0.05, 0.025, -0.04}, {-0.1, 0, -0.04}, {0.05, 0.025, 0}}, false);
    print("coupled points, fixed point only", r);
    CHECK(r.outside >= 1);
    CHECK(r.outside == r.forces.friction_violations);
}

// Points on two walls at once (a corner: wall 0 at x = 0.1 m, yaw 0, mu 0.8; wall 1 at
// y = 0.1 m, yaw 90 deg, mu 0.3): a sphere driven into the corner and down slides on both. Each
// point takes its own wall's friction and pyramid axes (t1 up the wall: world z for a vertical
// wall; t2 = n x t1), the fixed point ends with both inside their pyramids and both sliding on
// their face (max |f.t| within 2% of their own mu f.n), and the forces moved the body.
void points_on_two_walls() {
    dWorldID w = dWorldCreate();
    dWorldSetGravity(w, 0, 0, -9.81);
    {
        WallConfig front, side;
        front.distance = side.distance = 0.1;
        front.friction = 0.8;
        side.yaw = M_PI / 2;
        side.friction = 0.3;
        ContactModel cm(w, ContactConfig{}, {front, side}, Eigen::Vector3d::Zero(), kStep);
        dBodyID b = test_body(w);
        cm.add_sphere("ball", Part::RightHand, b, Eigen::Isometry3d::Identity(),
                      Eigen::Vector3d::Zero(), kRadius);
        const double c = 0.1 - kRadius + kDepth;  // kDepth inside both walls
        const Eigen::Vector3d v0(0.2, 0.2, -0.3);
        auto restore = [&] {
            dBodySetPosition(b, c, c, 0.5);
            const dQuaternion q = {1, 0, 0, 0};
            dBodySetQuaternion(b, q);
            dBodySetLinearVel(b, v0.x(), v0.y(), v0.z());
            dBodySetAngularVel(b, 0, 0, 0);
        };
        restore();
        cm.collide();
        CHECK(cm.num_points() == 2);
        int solves = 1;
        for (;; ++solves) {
            dWorldStep(w, kStep);
            if (cm.friction_converged() || solves == kMaxFrictionSolves) break;
            restore();
            cm.use_solved_normals();
        }
        const int lowered = cm.lower_to_admissible([&] {
            restore();
            dWorldStep(w, kStep);
        });
        std::printf("  corner: %d solves, %d lowered\n", solves, lowered);
        CHECK(cm.friction_converged());
        CHECK(lowered == 0);
        Eigen::Vector3d f = Eigen::Vector3d::Zero();
        int seen[2] = {0, 0};
        for (size_t i = 0; i < cm.num_points(); ++i) {
            const ContactModel::PointRow pr = cm.point_row(i);
            const int k = cm.point_wall(i);
            CHECK(k == 0 || k == 1);
            if (k != 0 && k != 1) continue;
            ++seen[k];
            CHECK(pr.mu == (k == 0 ? 0.8 : 0.3));
            CHECK((pr.n - cm.wall(static_cast<size_t>(k)).normal).norm() < 1e-12);
            CHECK((pr.t1 - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
            CHECK((pr.t2 - pr.n.cross(pr.t1)).norm() < 1e-12);
            const dJointFeedback& fb = cm.point_feedback(i);
            const Eigen::Vector3d fi(fb.f1[0], fb.f1[1], fb.f1[2]);
            const double cap = pr.mu * fi.dot(pr.n);
            const double ft = std::max(std::fabs(fi.dot(pr.t1)), std::fabs(fi.dot(pr.t2)));
            std::printf("    wall %d: mu f.n %.6g N, max |f.t| %.6g N, f.t1 %.6g N\n", k, cap, ft,
                        fi.dot(pr.t1));
            CHECK(cap > 10);                     // pressed into the wall
            CHECK_LE(ft, cap + 1e-6 + 1e-3 * cap);  // inside its own pyramid
            CHECK(ft >= 0.98 * cap);              // sliding: on its face
            CHECK(fi.dot(pr.t1) > 0);             // friction up the wall against the slide down
            f += fi;
        }
        CHECK(seen[0] == 1 && seen[1] == 1);
        const ContactForces cf = cm.forces();
        CHECK(cf.friction_violations == 0);
        const int hand = static_cast<int>(Part::RightHand);
        CHECK(cf.by_wall_points[0][hand] == 1 && cf.by_wall_points[1][hand] == 1);
        CHECK((cf.by_wall[0][hand] + cf.by_wall[1][hand] - cf.wall[hand]).norm() < 1e-12);
        // The reported forces moved the body.
        const dReal* v = dBodyGetLinearVel(b);
        const Eigen::Vector3d dp = kMass * (Eigen::Vector3d(v[0], v[1], v[2]) - v0);
        const Eigen::Vector3d gravity(0, 0, -9.81 * kMass);
        CHECK_LE((dp - kStep * (f + gravity)).norm(), 1e-12 + 1e-9 * kStep * f.norm());
    }
    dWorldDestroy(w);
}

}  // namespace

int main() {
    dInitODE2(0);
    RUN(points_on_two_walls);
    RUN(coupled_points_oscillate);
    RUN(vanishing_normal);
    RUN(without_lowering_outside);
    dCloseODE();
    return check::summary("sim_friction");
}
