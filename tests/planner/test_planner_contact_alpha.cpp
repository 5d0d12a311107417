// test_planner_contact_alpha.cpp - contact detection from the measured joint angles (and, after
// the first contact, the wall force estimated from the joint torques): touch, loss, touch again;
// alpha in contact (eq. 20-23) from the displacement of the hand.
#include <cmath>

#include "check.hpp"
#include "wb/planner/contact_alpha.hpp"

using namespace wb::planner;

namespace {

// URDF angles that put the hand at p (elbow-flexion branch).
Vec2 angles_for(const ArmModel& arm, const Vec2& p) {
    Vec2 q;
    bool ok = inverse_kinematics(arm, p, +1, &q);
    CHECK(ok);
    return urdf_from_paper(q);
}

// A hand that touched the estimated wall line (rule b) at x = 0.27 (sphere center; the line at
// 0.30), then is measured every 5 ms with the given hand position and normal force.
struct Touched {
    ContactAlpha ca;
    WallMotion w;
    double t = 0;
    Touched(const ArmModel& arm, const Mat2& k_c, const Mat2& k_cd, const AlphaParams& ap)
        : ca(arm, k_c, k_cd, 0.40, 0.0, ap) {
        w.rho = 0.30;
        ca.set_target(Vec2(0.27, 0.05));
        while (t < 0.0601) (void)step(Vec2(std::min(0.20 + 2.0 * t, 0.27), 0.05), 0.0, false);
    }
    // one telemetry sample: the hand at p, the wall's normal force fn (force_valid), settled
    double step(const Vec2& p, double fn, bool force_valid = true, bool settled = true) {
        ArmMeasurement m;
        m.urdf_angles = angles_for(coman_arm(), p);
        m.wall = &w;
        m.force_valid = force_valid;
        m.force_settled = settled;
        m.force = Vec2(-fn, 0.0);  // the vertical wall pushes back along -x
        const double a = ca.update(t, m);
        t += 0.005;
        return a;
    }
};

}  // namespace

int main() {
    const ArmModel arm = coman_arm();
    Mat2 k_cd;
    k_cd << 2000, 0, 0, 10000;
    Mat2 k_c;
    k_c << 6000, 1500, 1500, 3000;
    AlphaParams ap;
    ap.alpha_min = 0.2;

    check::run("hand_passing_the_wall_line_at_speed_is_not_contact", [&] {
        ContactAlpha ca(arm, k_c, k_cd, 0.30, 0.0, ap);
        // approach at 0.5 m/s and keep going (no wall there): never 'stopped'
        for (int k = 0; k <= 40; ++k) {
            double t = k * 0.005;
            Vec2 p(0.22 + 0.5 * t, 0.05);
            double a = ca.update(t, angles_for(arm, p));
            CHECK_NEAR(a, 1.0, 0.0);
        }
        CHECK(!ca.in_contact());
    });
    check::run("hand_stopped_by_the_wall_is_contact_after_hold", [&] {
        ContactAlpha ca(arm, k_c, k_cd, 0.30, 0.0, ap);
        double t_stop = 0.16;  // 0.22 + 0.5 * 0.16 = 0.30: the wall stops the hand here
        for (int k = 0; k <= 60; ++k) {
            double t = k * 0.005;
            Vec2 p(std::min(0.22 + 0.5 * t, 0.30), 0.05);
            (void)ca.update(t, angles_for(arm, p));
        }
        CHECK(ca.in_contact());
        // stopped from the first cycle at the wall; 20 ms hold at 200 Hz
        CHECK(ca.contact_time() >= t_stop + 0.02 - 1e-9 && ca.contact_time() <= t_stop + 0.03);
        CHECK_NEAR(ca.contact_point().x(), 0.30, 1e-6);
        CHECK_NEAR(ca.dp().norm(), 0.0, 1e-9);
        CHECK_NEAR(ca.last().alpha, 1.0, 0.0);  // dp = 0: no scaling
    });
    check::run("alpha_after_contact_is_the_projection_of_eq22", [&] {
        // an obtained stiffness stiffer than desired along the push: alpha inside (0.2, 1)
        Mat2 k_c_stiff;
        k_c_stiff << 20000, 3000, 3000, 15000;
        ContactAlpha ca(arm, k_c_stiff, k_cd, 0.30, 0.0, ap);
        for (int k = 0; k <= 60; ++k) {
            double t = k * 0.005;
            (void)ca.update(t, angles_for(arm, Vec2(std::min(0.22 + 0.5 * t, 0.30), 0.05)));
        }
        // pushed: the hand slides 8 mm down the wall and 2 mm into it
        Vec2 p = ca.contact_point() + Vec2(0.002, -0.008);
        double a = ca.update(0.40, angles_for(arm, p));
        Vec2 dp(0.002, -0.008);
        Vec2 fc = k_c_stiff * dp, fd = k_cd * dp;  // (16, -114) N and (4, -80) N: alpha 0.693
        double want = std::clamp(fd.dot(fc) / fc.squaredNorm(), 0.2, 1.0);
        CHECK_NEAR(ca.dp().x(), dp.x(), 1e-9);
        CHECK_NEAR(ca.dp().y(), dp.y(), 1e-9);
        CHECK_NEAR(a, want, 1e-9);
        CHECK_NEAR(a, 9184.0 / 13252.0, 1e-9);  // by hand: fd.fc / |fc|^2
    });
    check::run("wall_distance_follows_the_inclined_line", [&] {
        ContactAlpha ca(arm, k_c, k_cd, 0.30, 0.2, ap);
        // x = 0.2 z + 0.3: the point (0.32, 0.1) is on it
        CHECK_NEAR(ca.wall_distance(Vec2(0.32, 0.1)), 0.0, 1e-12);
        CHECK(ca.wall_distance(Vec2(0.25, 0.0)) < 0);
    });
    // Rule (a): the trunk has moved toward the wall since the plan, so the wall (in the shoulder
    // frame) is nearer than the planned hand position: the hand stops 8 cm short of its target.
    check::run("hand_stopped_short_of_its_target_is_contact", [&] {
        ContactAlpha ca(arm, k_c, k_cd, 0.30, 0.0, ap);
        ca.set_target(Vec2(0.30, 0.05));
        for (int k = 0; k <= 60; ++k) {
            double t = k * 0.005;
            (void)ca.update(t, angles_for(arm, Vec2(std::min(0.12 + 0.5 * t, 0.22), 0.05)));
        }
        CHECK(ca.in_contact());
        // stopped at t = 0.2 s; the 20 ms hold counts from the first still cycle
        CHECK(ca.contact_time() >= 0.2 + 0.02 - 1e-9 && ca.contact_time() <= 0.2 + 0.03);
        CHECK_NEAR(ca.contact_point().x(), 0.22, 1e-6);
    });
    check::run("hand_reaching_its_target_in_the_air_is_not_contact", [&] {
        // wall farther than planned: the hand arrives at its target and stays there
        ContactAlpha ca(arm, k_c, k_cd, 0.40, 0.0, ap);
        ca.set_target(Vec2(0.25, 0.05));
        for (int k = 0; k <= 80; ++k) {
            double t = k * 0.005;
            (void)ca.update(t, angles_for(arm, Vec2(std::min(0.12 + 0.5 * t, 0.25), 0.05)));
        }
        CHECK(!ca.in_contact());
    });
    check::run("hand_not_yet_moving_is_not_contact", [&] {
        // right after the trigger the hand is far from its target and still: no contact until it
        // has approached the target at all
        ContactAlpha ca(arm, k_c, k_cd, 0.30, 0.0, ap);
        ca.set_target(Vec2(0.30, 0.05));
        for (int k = 0; k <= 40; ++k) (void)ca.update(k * 0.005, angles_for(arm, Vec2(0.05, -0.35)));
        CHECK(!ca.in_contact());
    });
    // Rule (b) with the robot's estimate of the wall (leg odometry): the hand sphere (radius
    // 0.03 m around the wrist frame) at the wall line, within 1 mm, for 4 ms is contact; 2 mm
    // short is not, however long it stays there.
    check::run("hand_stopped_at_the_estimated_wall_is_contact_after_one_telemetry_period", [&] {
        ContactAlpha ca(arm, k_c, k_cd, 0.40, 0.0, ap);  // configured wall: far (not used)
        WallMotion w;
        w.rho = 0.30;  // the estimate: the sphere touches with its center at 0.27
        double t_stop = -1;
        for (int k = 0; k <= 100; ++k) {
            double t = k * 0.002;
            const double x = std::min(0.20 + 0.5 * t, 0.2695);  // stops 0.5 mm from the wall
            if (t_stop < 0 && x >= 0.2695 - 1e-12) t_stop = t;
            (void)ca.update(t, angles_for(arm, Vec2(x, 0.05)), &w);
        }
        CHECK(ca.in_contact());
        CHECK_NEAR(ca.wall_offset(), 0.0, 0.0);  // the estimate confirmed
        // stalled from the next sample (2 ms), then touch_hold_s (4 ms)
        CHECK(ca.contact_time() >= t_stop + 0.006 - 1e-9 && ca.contact_time() <= t_stop + 0.008);
        ContactAlpha short_of(arm, k_c, k_cd, 0.40, 0.0, ap);
        for (int k = 0; k <= 100; ++k)
            (void)short_of.update(k * 0.002, angles_for(arm, Vec2(std::min(0.20 + 0.5 * k * 0.002, 0.268), 0.05)), &w);
        CHECK(!short_of.in_contact());  // 2 mm short with no target beyond: the air
    });
    // The robot believes the wall nearer than it is: the hand crosses the believed line at speed
    // (no contact), meets the real wall 2 cm later on its way to a target still farther, and
    // stops there: contact, and the wall is learned 2 cm beyond the estimate.
    check::run("a_wall_farther_than_believed_is_found_where_it_stops_the_hand", [&] {
        ContactAlpha ca(arm, k_c, k_cd, 0.40, 0.0, ap);
        ca.set_target(Vec2(0.33, 0.05));
        WallMotion w;
        w.rho = 0.30;  // believed; the real wall stops the sphere's center at 0.29
        for (int k = 0; k <= 100; ++k) {
            const double t = k * 0.002;
            (void)ca.update(t, angles_for(arm, Vec2(std::min(0.20 + 0.5 * t, 0.29), 0.05)), &w);
            if (0.20 + 0.5 * t < 0.29 - 1e-9) CHECK(!ca.in_contact());  // crossing at speed
        }
        CHECK(ca.in_contact());
        CHECK_NEAR(ca.wall_offset(), 0.02, 1e-9);
        CHECK_NEAR(ca.wall_gap(), 0.0, 1e-9);
    });
    // Lost telemetry is not a hand that stopped: the hand moves toward its target at 0.5 m/s,
    // the planner cycles at 500 Hz, and the telemetry (200 Hz) goes silent for 30 ms (six
    // frames lost in a row: the master still holds the last angles). Judged on the
    // measurements' own times, nothing is decided in the silence and the motion is seen when
    // the frames come back; judged on the cycles' times (sample time unknown) the held angles
    // look like a hand stopped short of its target for 20 ms: a false contact.
    check::run("stale_telemetry_is_not_a_hand_stopped_short", [&] {
        for (const bool with_sample_time : {true, false}) {
            ContactAlpha ca(arm, k_c, k_cd, 0.40, 0.0, ap);
            ca.set_target(Vec2(0.30, 0.05));
            double sample_t = 0;
            for (int k = 0; k <= 150; ++k) {
                const double t = k * 0.002;
                const bool silent = t > 0.1 - 1e-9 && t < 0.13 - 1e-9;
                if (!silent && std::fmod(t + 1e-9, 0.005) < 0.002) sample_t = t;  // a new frame
                const Vec2 p(std::min(0.12 + 0.5 * sample_t, 0.28), 0.05);
                (void)ca.update(t, angles_for(arm, p), nullptr, with_sample_time ? sample_t : -1);
                if (t < 0.14 && with_sample_time) CHECK(!ca.in_contact());
            }
            if (with_sample_time) {
                CHECK(!ca.in_contact());  // still moving toward its target at the end
            } else {
                CHECK(ca.in_contact());
                CHECK(ca.contact_time() > 0.1 && ca.contact_time() < 0.13);  // in the silence
            }
        }
    });
    check::run("a_hand_that_stops_pushing_has_left_the_wall_and_goes_back_to_the_plan", [&] {
        Touched h(arm, k_c, k_cd, ap);
        CHECK(h.ca.in_contact() && h.ca.episodes() == 1);
        CHECK_NEAR(h.ca.wall_offset(), 0.0, 0.0);  // rule (b): the estimate was right
        // pressed 1 mm into the wall with 20 N: alpha of eq. 22 from dp = p - p_ref (the plan)
        double a = h.step(Vec2(0.271, 0.05), 20.0);
        CHECK(h.ca.in_contact());
        AlphaParams ap2 = ap;
        CHECK_NEAR(a, alpha_scaling(k_c, k_cd, Vec2(0.001, 0.0), ap2).alpha, 1e-9);
        // the force fades below release_force (1 N) at the same place: two samples of less than
        // 1 N do not suffice (10 ms), the third does; alpha is 1 again (the plan's stiffness)
        (void)h.step(Vec2(0.27, 0.05), 0.5);
        (void)h.step(Vec2(0.27, 0.05), 0.4);
        CHECK(h.ca.in_contact());
        const double t_loss = h.t;
        a = h.step(Vec2(0.27, 0.05), 0.3);
        CHECK(!h.ca.in_contact());
        CHECK_NEAR(a, 1.0, 0.0);
        const auto ch = h.ca.take_changes();
        CHECK(ch.size() == 2 && ch[0].on && !ch[1].on && ch[1].episode == 1);
        CHECK_NEAR(ch[1].t, t_loss, 1e-12);
        // resting where it stopped pushing, it has not come back, however long, until it pushes
        // again (above touch_force, 4 N)
        for (int k = 0; k < 20; ++k) CHECK_NEAR(h.step(Vec2(0.27, 0.05), 2.0), 1.0, 0.0);
        CHECK(!h.ca.in_contact());
        (void)h.step(Vec2(0.27, 0.05), 6.0);
        (void)h.step(Vec2(0.27, 0.05), 6.0);
        CHECK(h.ca.in_contact() && h.ca.episodes() == 2);
    });
    check::run("a_hand_that_left_the_wall_and_comes_back_is_in_contact_again", [&] {
        Touched h(arm, k_c, k_cd, ap);
        // the robot moves back: the hand 5 mm off the wall (no force), then a push brings it back
        for (int k = 0; k < 4; ++k) (void)h.step(Vec2(0.265, 0.05), 0.0);
        CHECK(!h.ca.in_contact());
        // back within 1 mm of the wall, even before the force estimate settles (an impact): the
        // learned wall line decides
        (void)h.step(Vec2(0.2695, 0.05), 30.0, true, false);
        CHECK(!h.ca.in_contact());  // touch_hold_s: one more sample
        (void)h.step(Vec2(0.2697, 0.05), 30.0, true, false);
        CHECK(h.ca.in_contact() && h.ca.episodes() == 2);
        const auto ch = h.ca.take_changes();
        CHECK(ch.size() == 3 && ch[2].on && ch[2].episode == 2);
    });
    check::run("an_impact_or_one_outlying_force_sample_ends_no_contact", [&] {
        Touched h(arm, k_c, k_cd, ap);
        // an impact: the estimate says 0 N (wrong: the arm's accelerations are not resolved) but
        // is not settled: nothing is decided from it
        for (int k = 0; k < 6; ++k) (void)h.step(Vec2(0.27, 0.05), 0.0, true, false);
        CHECK(h.ca.in_contact());
        // settled, one sample of 0.2 N between samples of 15 N: still in contact
        for (int k = 0; k < 6; ++k) (void)h.step(Vec2(0.27, 0.05), k == 3 ? 0.2 : 15.0);
        CHECK(h.ca.in_contact());
        // without an observable force (a straight elbow) the hand leaves by the wall line alone:
        // 3 mm off it for 10 ms
        for (int k = 0; k < 2; ++k) (void)h.step(Vec2(0.2665, 0.05), 0.0, false);
        CHECK(h.ca.in_contact());
        (void)h.step(Vec2(0.2665, 0.05), 0.0, false);
        CHECK(!h.ca.in_contact());
    });
    check::run("a_hand_that_carries_load_stays_in_contact_whatever_the_wall_line_says", [&] {
        Touched h(arm, k_c, k_cd, ap);
        // the hand's odometry drifts 4 mm off the learned line (more than release_tol, 3 mm)
        // while it carries 60 N (above refine_force: the line does not follow it): the force
        // decides, the hand is on the wall (the old rule ended this contact and the robot fell)
        for (int k = 0; k < 20; ++k) (void)h.step(Vec2(0.266, 0.05), 60.0);
        CHECK(h.ca.in_contact() && h.ca.episodes() == 1);
        // the same place without load: it has left (release_hold_s: the third sample)
        for (int k = 0; k < 2; ++k) (void)h.step(Vec2(0.266, 0.05), 0.3);
        CHECK(h.ca.in_contact());
        (void)h.step(Vec2(0.266, 0.05), 0.3);
        CHECK(!h.ca.in_contact());
    });
    check::run("after_a_strike_a_line_off_by_a_centimetre_ends_no_contact_the_hand_pushes_on", [&] {
        Touched h(arm, k_c, k_cd, ap);
        // the strike's odometry puts the hand 8 mm off the learned line while the (unsettled)
        // estimate says it pushes 150 N: the line alone does not end the contact
        for (int k = 0; k < 10; ++k) (void)h.step(Vec2(0.262, 0.05), 150.0, true, false);
        CHECK(h.ca.in_contact() && h.ca.episodes() == 1);
        // unsettled and not pushing, 8 mm off: it has left (the line decides)
        for (int k = 0; k < 3; ++k) (void)h.step(Vec2(0.262, 0.05), 0.5, true, false);
        CHECK(!h.ca.in_contact());
        // settled, pushing 20 N at the same place, 8 mm off the old line (inside the belief's
        // 5 cm window): contact again, and the wall is learned there
        (void)h.step(Vec2(0.262, 0.05), 20.0);
        (void)h.step(Vec2(0.262, 0.05), 20.0);
        CHECK(h.ca.in_contact() && h.ca.episodes() == 2);
        CHECK_NEAR(h.ca.wall_offset(), -0.008, 1e-6);
        // pushing 20 N 6 cm off the line (outside the window): no contact there
        Touched g(arm, k_c, k_cd, ap);
        for (int k = 0; k < 3; ++k) (void)g.step(Vec2(0.262, 0.05), 0.5);
        CHECK(!g.ca.in_contact());
        for (int k = 0; k < 4; ++k) (void)g.step(Vec2(0.21, 0.05), 20.0);
        CHECK(!g.ca.in_contact() && g.ca.episodes() == 1);
    });
    check::run("the_wall_that_stopped_the_hand_short_is_where_the_contact_rules_look", [&] {
        // The robot believes the wall at 0.40; the real one stops the hand 15 cm short of its
        // plan (rule a). The learned line is there: leaving it by 3.5 mm is a loss, coming back
        // to it a contact, though the estimate's line is 15 cm away.
        ContactAlpha ca(arm, k_c, k_cd, 0.40, 0.0, ap);
        WallMotion w;
        w.rho = 0.40;
        ca.set_target(Vec2(0.37, 0.05));
        double t = 0;
        auto step = [&](double x) {
            ArmMeasurement m;
            m.urdf_angles = angles_for(arm, Vec2(x, 0.05));
            m.wall = &w;
            (void)ca.update(t, m);
            t += 0.005;
        };
        for (int k = 0; k <= 16; ++k) step(std::min(0.20 + 0.5 * k * 0.005, 0.22));
        CHECK(ca.in_contact());
        CHECK_NEAR(ca.wall_offset(), 0.22 + 0.03 - 0.40, 1e-6);
        for (int k = 0; k < 3; ++k) step(0.2165);
        CHECK(!ca.in_contact());
        for (int k = 0; k < 2; ++k) step(0.2199);
        CHECK(ca.in_contact() && ca.episodes() == 2);
    });
    check::run("dp_is_the_displacement_from_the_plans_rest_under_the_arms_weight", [&] {
        // The planned posture sags by rest_offset under the arm's weight: that is where the
        // impedance holds the hand with nothing else on it, and dp is measured from there (the
        // wall's part); with kContact from the hand where the contact began.
        const Vec2 q_plan = angles_for(arm, Vec2(0.27, 0.05));
        const Vec2 sag(0.02, 0.01);  // URDF: both joints pulled backward/down by the weight
        const Vec2 rest = forward_kinematics(arm, paper_from_urdf(q_plan + sag)).hand;
        for (const DpReference ref : {DpReference::kPlan, DpReference::kContact}) {
            ContactParams cp;
            cp.dp_from = ref;
            ContactAlpha ca(arm, k_c, k_cd, 0.30, 0.0, ap, cp);
            ca.set_target(Vec2(0.27, 0.05), q_plan);
            WallMotion w;
            w.rho = rest.x() + 0.03;  // the wall where the sagged hand rests
            ArmMeasurement m;
            m.wall = &w;
            m.rest_offset = sag;
            for (int k = 0; k < 4; ++k) {  // it lands 1 cm below its rest, on the wall
                m.urdf_angles = angles_for(arm, rest + Vec2(0.0, -0.01));
                (void)ca.update(k * 0.005, m);
            }
            CHECK(ca.in_contact());
            CHECK_NEAR((ca.contact_point() - rest).y(), -0.01, 1e-9);
            const Vec2 p = rest + Vec2(-0.004, 0.002);  // compressed 4 mm, 2 mm up the wall
            m.urdf_angles = angles_for(arm, p);
            const double a = ca.update(0.05, m);
            const Vec2 want_dp = ref == DpReference::kPlan ? p - rest : p - ca.contact_point();
            CHECK_NEAR(ca.dp().x(), want_dp.x(), 1e-9);
            CHECK_NEAR(ca.dp().y(), want_dp.y(), 1e-9);
            CHECK_NEAR(a, alpha_scaling(k_c, k_cd, want_dp, ap).alpha, 1e-12);
        }
    });
    return check::summary("planner_contact_alpha");
}
