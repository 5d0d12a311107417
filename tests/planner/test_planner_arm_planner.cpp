// test_planner_arm_planner.cpp - the planner's sequence: arms at rest until the trigger, the
// eq. 19 result commanded when it fires (Fig. 4a for the paper's wall), alpha after contact,
// the stabilizer-only control never moving the arms.
#include <cmath>

#include "check.hpp"
#include "wb/planner/arm_planner.hpp"
#include "wb/planner/feasibility.hpp"

using namespace wb::planner;

int main() {
    check::run("rest_until_trigger_then_the_optimized_posture", [] {
        // The paper's problem as it states it (Fig. 4a): the hand's point on the wall line
        // rho = 0.30, no sphere radius, no approach constraint, the full shoulder range.
        ArmPlannerConfig cfg;
        cfg.hand_radius = 0;
        cfg.approach_clear = false;
        cfg.reach_shoulder_max = 1.6581;
        cfg.replan_period = 0;  // planned once, at the trigger
        ArmPlanner pl(cfg);
        std::array<Vec2, 2> hanging{{cfg.rest, cfg.rest}};
        PlannerOutput o;
        for (int k = 0; k < 100; ++k) {  // trunk upright
            o = pl.update(k * 0.005, 0.05, hanging);
            CHECK_NEAR(o.joint[0][0].q_d, cfg.rest.x(), 0.0);
            CHECK_NEAR(o.joint[1][1].k_qi, cfg.rest_k_qi, 0.0);
            CHECK(!o.send_alpha[0]);
        }
        CHECK(!pl.triggered());
        // the trunk pitches past theta_th = 0.3672 rad for longer than the debounce
        for (int k = 100; k < 110; ++k) o = pl.update(k * 0.005, 0.40, hanging);
        CHECK(pl.triggered());
        const Result& r = pl.optimization(0);
        CHECK(r.feasible);
        // Fig. 4a: K_qi = diag(120, 120), q within 0.1 rad of [-0.67, 1.44] (paper convention)
        CHECK_NEAR(r.k_qi.x(), 120.0, 1e-6);
        CHECK_NEAR(r.k_qi.y(), 120.0, 1e-6);
        CHECK_NEAR(r.q.x(), -0.67, 0.1);
        CHECK_NEAR(r.q.y(), 1.44, 0.1);
        for (int arm = 0; arm < 2; ++arm) {
            CHECK_NEAR(o.joint[arm][0].q_d, r.q_urdf.x(), 0.0);
            CHECK_NEAR(o.joint[arm][1].q_d, r.q_urdf.y(), 0.0);
            CHECK_NEAR(o.joint[arm][0].k_qi, 120.0, 1e-6);
            CHECK(o.send_alpha[arm]);
            CHECK_NEAR(o.alpha[arm], 1.0, 0.0);  // no contact yet
        }
        auto ev = pl.take_events();
        CHECK(ev.size() == 3);  // the trigger, one optimization per arm
        CHECK(ev[0].kind == "trigger" && ev[1].kind == "optimization" &&
              ev[2].kind == "optimization");
        CHECK(ev[1].detail.find("status ok") != std::string::npos);
        CHECK(pl.take_plans().size() == 2);
    });
    check::run("alpha_once_the_hand_is_stopped_on_the_wall", [] {
        ArmPlannerConfig cfg;
        cfg.replan_period = 0;  // one plan: the hand stays at it
        ArmPlanner pl(cfg);
        std::array<Vec2, 2> hanging{{cfg.rest, cfg.rest}};
        for (int k = 0; k < 10; ++k) (void)pl.update(k * 0.005, 0.40, hanging);
        const Result& r = pl.optimization(0);
        // both arms arrive at the optimized posture (hand on the wall) and stay: contact
        std::array<Vec2, 2> at_wall{{r.q_urdf, r.q_urdf}};
        PlannerOutput o;
        for (int k = 10; k < 30; ++k) o = pl.update(k * 0.005, 0.40, at_wall);
        CHECK(pl.contact(0)->in_contact() && pl.contact(1)->in_contact());
        CHECK_NEAR(o.alpha[0], 1.0, 0.0);  // dp = 0
        // the right hand is pushed 1 cm down the wall (the body sags): alpha < 1
        Vec2 q;
        Vec2 p = pl.contact(0)->contact_point() + Vec2(0.0, -0.01);
        CHECK(inverse_kinematics(coman_arm(), p, +1, &q));
        std::array<Vec2, 2> pushed{{urdf_from_paper(q), r.q_urdf}};
        o = pl.update(0.2, 0.40, pushed);
        AlphaParams ap;
        ap.alpha_min = cfg.alpha_min;
        double want = alpha_scaling(r.k_c, cfg.k_cd, Vec2(0.0, -0.01), ap).alpha;
        CHECK_NEAR(o.alpha[0], want, 1e-6);
        CHECK_NEAR(o.alpha[1], 1.0, 0.0);
        int contacts = 0;
        for (const auto& e : pl.take_events()) contacts += e.kind == "contact";
        CHECK(contacts == 2);
    });
    check::run("stabilizer_only_control_keeps_the_arms_down", [] {
        ArmPlannerConfig cfg;
        cfg.arms_enabled = false;
        ArmPlanner pl(cfg);
        std::array<Vec2, 2> hanging{{cfg.rest, cfg.rest}};
        PlannerOutput o;
        for (int k = 0; k < 50; ++k) o = pl.update(k * 0.005, 0.5, hanging);
        CHECK(pl.triggered());  // it still detects the fall (and logs it) ...
        CHECK_NEAR(o.joint[0][0].q_d, cfg.rest.x(), 0.0);  // ... but the arms stay at rest
        CHECK(!o.send_alpha[0]);
    });
    check::run("the_plan_puts_the_hand_sphere_on_the_wall_and_reaches_it_clear", [] {
        // Defaults: the sphere touches (its center hand_radius off the wall line), the shoulder
        // reaches forward only, and the drive-limited way there from the hanging arm keeps hand
        // and elbow behind the wall line until they arrive.
        ArmPlannerConfig cfg;
        ArmPlanner pl(cfg);
        std::array<Vec2, 2> hanging{{cfg.rest, cfg.rest}};
        for (int k = 0; k < 10; ++k) (void)pl.update(k * 0.005, 0.40, hanging);
        const Result& r = pl.optimization(0);
        CHECK(r.feasible && r.status == Status::kOk);
        CHECK_NEAR(r.hand.x() - 0.30 + 0.03, 0.0, 1e-6);  // vertical wall: x = L - r
        CHECK(r.q_urdf.x() <= cfg.reach_shoulder_max + 1e-9);
        Problem p;
        p.rho = 0.27;
        p.has_approach = true;
        p.approach_from = paper_from_urdf(cfg.rest);
        CHECK(approach_margin(p, r.q) <= 1e-9);
        CHECK_NEAR(r.residuals.approach, approach_margin(p, r.q), 1e-12);
        // without the constraint the drive-limited swing of eq. 19's optimum would cross the wall
        // before arriving (the forearm swings out past the line): the constraint is active here
        ArmPlannerConfig free = cfg;
        free.approach_clear = false;
        ArmPlanner pf(free);
        for (int k = 0; k < 10; ++k) (void)pf.update(k * 0.005, 0.40, hanging);
        CHECK(approach_margin(p, pf.optimization(0).q) > 0.01);
    });
    check::run("the_standing_plan_is_for_the_wall_as_known_standing_and_is_made_once", [] {
        // The default (the paper's reading): eq. 19 for the configured wall in the shoulder frame
        // of the initial stance, whatever the estimate says of the falling trunk, planned once.
        ArmPlannerConfig cfg;
        cfg.wall_distance = 0.32;
        ArmPlanner pl(cfg);
        PlannerInput in;
        in.arm_angles = {{cfg.rest, cfg.rest}};
        in.wall_estimated = true;
        for (auto& w : in.wall) w.rho = 0.17, w.rho_rate = -0.4;  // the trunk near the wall
        in.lean = 0.50;
        for (int k = 0; k < 40; ++k) {
            for (auto& w : in.wall) w.rho = 0.17 - 0.4 * k * 0.002;
            (void)pl.update(k * 0.002, in);
        }
        CHECK(pl.triggered());
        CHECK(pl.plans(0) == 1 && pl.plans(1) == 1);
        CHECK_NEAR(pl.planned_wall(0).rho, 0.32, 0.0);
        CHECK_NEAR(pl.optimization(0).hand.x(), 0.32 - cfg.hand_radius, 1e-6);
        CHECK(pl.take_plans().size() == 2);
    });
    check::run("plans_for_the_wall_at_the_hands_arrival_and_replans_while_reaching", [] {
        ArmPlannerConfig cfg;
        cfg.reach_wall = ReachWall::kEstimated;
        ArmPlanner pl(cfg);
        PlannerInput in;
        in.arm_angles = {{cfg.rest, cfg.rest}};
        in.wall_estimated = true;
        for (auto& w : in.wall) w.rho = 0.30, w.rho_rate = -0.4;  // the trunk closing in
        in.lean = 0.40;
        for (int k = 0; k < 6; ++k) (void)pl.update(k * 0.002, in);  // 10 ms debounce
        CHECK(pl.triggered());
        const Result& r = pl.first_optimization(0);
        const double T = pl.reach_time(cfg.rest, r);
        CHECK(T > cfg.reach_time_base && T < 0.4);
        // the plan's wall is the estimate predicted at the arrival (the last of two rounds of
        // the reach-time fixed point: within a few mm of its own arrival)
        CHECK_NEAR(pl.planned_wall(0).rho, 0.30 - 0.4 * T, 0.01);
        CHECK_NEAR(r.hand.x(), pl.planned_wall(0).rho - 0.03, 1e-6);
        // while the hand is on its way, a new plan every 10 ms for the wall as it comes
        for (int k = 6; k < 31; ++k) {
            for (auto& w : in.wall) w.rho = 0.30 - 0.4 * k * 0.002;
            (void)pl.update(k * 0.002, in);
        }
        CHECK(pl.plans(0) == 1 + 5);  // at 0.020, 0.030, ..., 0.060 s
        CHECK(pl.take_plans().size() == 2 * 6);
        // predict off: the wall as it is at the trigger
        ArmPlannerConfig now = cfg;
        now.predict = false;
        ArmPlanner pn(now);
        for (auto& w : in.wall) w.rho = 0.30;
        for (int k = 0; k < 6; ++k) (void)pn.update(k * 0.002, in);
        CHECK(pn.triggered());
        CHECK_NEAR(pn.planned_wall(0).rho, 0.30, 1e-12);
    });
    check::run("sagittal_wall_line_of_a_turned_wall", [] {
        // yaw 0: eq. 13's line itself (rho = L, mu, |n_2| = 1), bitwise
        WallMotion m;
        CHECK(sagittal_wall_line({0.30, 0.2, 0.0}, -0.0825, &m));
        CHECK(m.rho == 0.30 && m.mu == 0.2 && m.normal_in_plane == 1.0);
        // any yaw: points of the arm's plane on the line are on the plane, and a point d off the
        // line (along its unit normal) is d |n_2| off the plane
        for (double yaw : {-1.2, -0.5, 0.3, 0.9}) {
            for (double y : {-0.0825, 0.0825}) {
                const WallPlaneSpec w{0.35, -0.15, yaw};
                CHECK(sagittal_wall_line(w, y, &m));
                auto plane = [&](double x, double z) {  // signed distance, + beyond the wall
                    return (std::cos(yaw) * x + std::sin(yaw) * y - w.incline * z - w.distance) /
                           std::sqrt(1 + w.incline * w.incline);
                };
                for (double z : {-0.3, 0.0, 0.2}) {
                    CHECK_NEAR(plane(m.mu * z + m.rho, z), 0.0, 1e-12);
                    const Vec2 n = Vec2(1, -m.mu) / std::sqrt(1 + m.mu * m.mu);
                    const Vec2 p = Vec2(m.mu * z + m.rho, z) - 0.05 * n;
                    CHECK_NEAR(plane(p.x(), p.y()), -0.05 * m.normal_in_plane, 1e-12);
                }
            }
        }
        // a wall at the side has no line x = mu' z + rho' in the arm's plane (none when vertical,
        // a horizontal one when inclined), nor one behind the robot: not planned for
        WallMotion kept;
        kept.rho = 7;
        CHECK(!sagittal_wall_line({0.25, 0.0, M_PI / 2}, 0.0825, &kept));
        CHECK(!sagittal_wall_line({0.25, 0.5, M_PI / 2}, 0.0825, &kept));
        CHECK(!sagittal_wall_line({0.25, 0.0, M_PI}, 0.0825, &kept));
        CHECK(!sagittal_wall_line({0.25, 0.0, -2.0}, -0.0825, &kept));
        CHECK(kept.rho == 7);
    });
    check::run("turned_wall_each_hand_sphere_planned_onto_the_plane", [] {
        // The wall turned 30 deg toward the left and inclined: each arm plans for the wall's
        // line in its own plane (the right shoulder is further from it), and the planned hand
        // sphere (radius 0.03 m around the wrist frame) touches the plane itself.
        ArmPlannerConfig cfg;
        cfg.wall_yaw = 30 * M_PI / 180;
        cfg.wall_mu = 0.1;
        cfg.replan_period = 0;
        ArmPlanner pl(cfg);
        std::array<Vec2, 2> hanging{{cfg.rest, cfg.rest}};
        for (int k = 0; k < 10; ++k) (void)pl.update(k * 0.005, 0.40, hanging);
        CHECK(pl.triggered());
        CHECK_NEAR(pl.standing_wall(0).rho - pl.standing_wall(1).rho,
                   2 * 0.1558 * std::tan(cfg.wall_yaw), 1e-12);
        for (int arm = 0; arm < 2; ++arm) {
            CHECK(pl.faces_wall(arm));
            const Result& r = pl.optimization(arm);
            CHECK(r.feasible);
            const double c = std::cos(cfg.wall_yaw), s = std::sin(cfg.wall_yaw);
            const double d = (c * r.hand.x() + s * cfg.shoulder_y[arm] - cfg.wall_mu * r.hand.y() -
                              cfg.wall_distance) /
                             std::sqrt(1 + cfg.wall_mu * cfg.wall_mu);
            CHECK_NEAR(d, -cfg.hand_radius, 1e-7);
        }
        // the left hand (nearer the wall) reaches less far forward than the right
        CHECK(pl.optimization(1).hand.x() < pl.optimization(0).hand.x() - 0.05);
    });
    check::run("wall_parallel_to_the_arms_they_stay_at_rest", [] {
        // A wall at the robot's left (yaw 90 deg): eq. 1 fires on the lean toward it, but the
        // planar arms cannot leave their sagittal planes: both stay at rest, and say why.
        ArmPlannerConfig cfg;
        cfg.wall_yaw = M_PI / 2;
        ArmPlanner pl(cfg);
        std::array<Vec2, 2> hanging{{cfg.rest, cfg.rest}};
        PlannerOutput o;
        for (int k = 0; k < 10; ++k) o = pl.update(k * 0.005, 0.40, hanging);
        CHECK(pl.triggered());
        for (int arm = 0; arm < 2; ++arm) {
            CHECK(!pl.faces_wall(arm));
            for (int j = 0; j < 2; ++j) {
                CHECK_NEAR(o.joint[arm][j].q_d, cfg.rest[j], 0.0);
                CHECK_NEAR(o.joint[arm][j].k_qi, cfg.rest_k_qi, 0.0);
            }
            CHECK(!o.send_alpha[arm]);
        }
        auto ev = pl.take_events();
        CHECK(ev.size() == 3);
        CHECK(ev[1].detail.find("parallel") != std::string::npos);
        CHECK(pl.take_plans().empty());
        // a wall behind the robot (yaw 180 deg): the same, never a plan with zero stiffness
        ArmPlannerConfig back = cfg;
        back.wall_yaw = M_PI;
        ArmPlanner pb(back);
        for (int k = 0; k < 10; ++k) o = pb.update(k * 0.005, 0.40, hanging);
        CHECK(pb.triggered() && !pb.faces_wall(0) && !pb.faces_wall(1));
        for (int arm = 0; arm < 2; ++arm)
            for (int j = 0; j < 2; ++j) CHECK_NEAR(o.joint[arm][j].k_qi, cfg.rest_k_qi, 0.0);
        CHECK(pb.take_plans().empty());
    });
    return check::summary("planner_arm_planner");
}
