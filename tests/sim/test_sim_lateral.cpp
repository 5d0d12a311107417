// test_sim_lateral.cpp - the lower-body stabilizer against lateral pushes (arms held by the PD
// stand-in, no arm reaction): the waist roll loop keeps the upper body erect in roll as the
// pitch loop does in pitch (stabilizer.hpp), inside the waist roll drive's effort and with every
// foot force admissible; without the loop (StabilizerConfig::waist_roll_loop = false) the same
// push rolls the torso measurably further; a sideways fall is detected as a fall.
#include <cmath>
#include <cstdio>

#include "check.hpp"
#include "wb/sim/pd_standin.hpp"
#include "wb/sim/simulator.hpp"

using namespace wb::sim;

namespace {

struct Outcome {
    double max_torso_roll = 0;     // max |chest roll in the world| after the push start [rad]
    double max_pelvis_roll = 0;    // max |pelvis roll| [rad]
    double final_torso_roll = 0;   // at the end [rad]
    double max_waist_roll_tau = 0; // max |WaistSag drive torque| [Nm]
    double waist_roll_effort = 0;  // its bound [Nm] (URDF effort)
    double min_foot_fz = 1e9;      // min vertical floor force of either foot [N]
    double max_foot_ratio = 0;     // max over steps and feet of max(|fx|, |fy|) / (mu fz)
    double max_point_ratio = 0;    // the simulation's own per-point figure (ContactForces)
    long friction_violations = 0;  // points outside their pyramid, summed over the steps
    FallStatus fall;
};

int joint(const Simulator& sim, const char* name) {
    const auto& n = sim.joint_names();
    for (size_t j = 0; j < n.size(); ++j)
        if (n[j] == name) return static_cast<int>(j);
    return -1;
}

// One push of `magnitude` N for 0.2 s from 0.5 s (sim_push's timing) in world `direction`.
Outcome run(ScenarioConfig c, PushPoint point, double dir_y, double magnitude, double seconds) {
    PushConfig p;
    p.start = 0.5;
    p.duration = 0.2;
    p.magnitude = magnitude;
    p.direction = {0.0, dir_y, 0.0};
    p.point = point;
    c.pushes.push_back(p);
    Simulator sim(c);
    PdStandIn arms(c.sea, 20.0, 1.0, c.step);
    const int waist_roll = joint(sim, "WaistSag");
    CHECK(waist_roll >= 0);
    const double mu = c.contact.floor_friction;
    Outcome o;
    while (sim.time() < seconds - 1e-9) {
        arms.step(sim);
        sim.step();
        const RobotTruth t = sim.truth();
        o.friction_violations += t.contacts.friction_violations;
        o.max_point_ratio = std::max(o.max_point_ratio, t.contacts.max_friction_ratio);
        o.max_waist_roll_tau = std::max(o.max_waist_roll_tau, std::fabs(t.tau[waist_roll]));
        o.waist_roll_effort = t.effort[waist_roll];
        for (Part f : {Part::RightFoot, Part::LeftFoot}) {
            const Eigen::Vector3d& F = t.contacts.floor[static_cast<int>(f)];
            o.min_foot_fz = std::min(o.min_foot_fz, F.z());
            // The floor's pyramid axes are world x and y (contact.cpp): a sum of forces each
            // inside it is inside it too.
            if (F.z() > 0)
                o.max_foot_ratio =
                    std::max(o.max_foot_ratio, std::max(std::fabs(F.x()), std::fabs(F.y())) /
                                                   (mu * F.z()));
            else if (F.head<2>().norm() > 1e-9)
                o.max_foot_ratio = 1e9;  // a tangential force without a normal one
        }
        if (sim.time() > p.start) {
            o.max_torso_roll = std::max(o.max_torso_roll, std::fabs(t.torso_roll));
            o.max_pelvis_roll = std::max(o.max_pelvis_roll, std::fabs(t.pelvis_roll));
            o.final_torso_roll = t.torso_roll;
        }
        if (sim.fall().fallen) break;
    }
    o.fall = sim.fall();
    std::printf("  %s %.0f N x 0.2 s along %+.0f y, roll loop %d: max |torso roll| %.4f rad, max "
                "|pelvis roll| %.4f rad, final torso roll %+.4f, max |WaistSag tau| %.1f of %.0f "
                "Nm, min foot Fz %.1f N, foot friction ratio %.3f (points %.3f), violations %ld, "
                "fallen %d (%s at %.3f s)\n",
                to_string(point), magnitude, dir_y, c.stabilizer.waist_roll_loop,
                o.max_torso_roll, o.max_pelvis_roll, o.final_torso_roll, o.max_waist_roll_tau,
                o.waist_roll_effort, o.min_foot_fz, o.max_foot_ratio, o.max_point_ratio,
                o.friction_violations, o.fall.fallen, o.fall.reason.c_str(), o.fall.time);
    return o;
}

// Physics invariants of any stabilizer-only run: the waist roll drive inside its URDF effort
// (50 Nm), no friction point outside its pyramid, the feet never pulled (fz >= 0) and their net
// force inside the pyramid (ratio <= 1 with the contact model's 1e-3 relative tolerance).
void check_admissible(const Outcome& o) {
    CHECK_NEAR(o.waist_roll_effort, 50.0, 1e-9);
    CHECK_LE(o.max_waist_roll_tau, o.waist_roll_effort * (1 + 1e-9));
    CHECK(o.friction_violations == 0);
    CHECK(o.min_foot_fz >= 0);
    CHECK_LE(o.max_foot_ratio, 1.0 + 1e-3);
    CHECK_LE(o.max_point_ratio, 1.0 + 1e-3);
}

ScenarioConfig with_roll_loop(bool on) {
    ScenarioConfig c;
    c.wall.enabled = false;  // lateral pushes: the front wall plays no part
    c.stabilizer.waist_roll_loop = on;
    return c;
}

// The lateral push of these tests: 40 N x 0.2 s (8 N s), 0.6 of the largest the stabilizer
// alone survives at the chest (13.6 N s) and 0.65 of that at one shoulder (12.3 N s; README
// "Lower-body stabilizer", measured by bisection in trials).
constexpr double kTrunkPush = 40.0;

// With the roll loop the robot stays up and the chest stays erect in roll: within 0.05 rad
// (the pitch loop's paper-trial figure is 0.04 rad; the waist's 0.52 rad range is not used up)
// and back within 0.01 rad 2.3 s after the push.
void lateral_trunk_push_torso_erect() {
    const Outcome o = run(with_roll_loop(true), PushPoint::Trunk, +1, kTrunkPush, 3.0);
    CHECK(!o.fall.fallen);
    CHECK(o.max_pelvis_roll > 0.01);  // a real push: the pelvis rolled
    CHECK_LE(o.max_torso_roll, 0.05);
    CHECK_LE(std::fabs(o.final_torso_roll), 0.01);
    check_admissible(o);
}

// Without the loop (the waist roll servo held at 0 relative to the pelvis) the same push rolls
// the chest at least 1.5x as far: the loop is what keeps it erect.
void without_roll_loop_torso_rolls_more() {
    const Outcome on = run(with_roll_loop(true), PushPoint::Trunk, +1, kTrunkPush, 1.5);
    const Outcome off = run(with_roll_loop(false), PushPoint::Trunk, +1, kTrunkPush, 1.5);
    CHECK(!off.fall.fallen);
    CHECK(off.max_torso_roll > 1.5 * on.max_torso_roll);
    check_admissible(off);
}

// On one shoulder toward -y (an asymmetric load: roll and yaw): the same bounds.
void lateral_shoulder_push_torso_erect() {
    const Outcome o = run(with_roll_loop(true), PushPoint::RightShoulder, -1, kTrunkPush, 3.0);
    CHECK(!o.fall.fallen);
    CHECK(o.max_pelvis_roll > 0.01);
    CHECK_LE(o.max_torso_roll, 0.05);
    CHECK_LE(std::fabs(o.final_torso_roll), 0.01);
    check_admissible(o);
}

// A lateral push far beyond what the stabilizer survives (200 N x 0.2 s, 40 N s) is a fall,
// detected by the roll criteria (fall.hpp) before the pelvis is low, and physically admissible
// up to it.
void sideways_fall_detected() {
    const Outcome o = run(with_roll_loop(true), PushPoint::Trunk, -1, 200.0, 2.5);
    CHECK(o.fall.fallen);
    CHECK(o.fall.reason == "pelvis roll above limit" || o.fall.reason == "torso roll above limit");
    check_admissible(o);
}

// The criterion itself: torso roll past the tilt limit with an upright pelvis is a fall (the
// upper body folded sideways at the waist), as torso pitch is; just inside it is not.
void fall_criterion_torso_roll() {
    ContactForces none;
    FallDetector inside;
    inside.update(1.0, 0.0, 0.0, 0.0, -0.69, 0.47, none);
    CHECK(!inside.status().fallen);
    FallDetector past;
    past.update(1.0, 0.0, 0.0, 0.0, 0.71, 0.47, none);
    CHECK(past.status().fallen);
    CHECK(past.status().reason == "torso roll above limit");
    FallDetector side;
    ContactForces trunk_on_floor;
    trunk_on_floor.floor_points[static_cast<int>(Part::Trunk)] = 1;
    side.update(2.0, 0.0, 0.3, 0.0, 0.3, 0.47, trunk_on_floor);
    CHECK(side.status().reason == "trunk touches the floor");
    CHECK_NEAR(side.status().time, 2.0, 0.0);
}

}  // namespace

int main() {
    RUN(fall_criterion_torso_roll);
    RUN(lateral_trunk_push_torso_erect);
    RUN(without_roll_loop_torso_rolls_more);
    RUN(lateral_shoulder_push_torso_erect);
    RUN(sideways_fall_detected);
    return check::summary("sim_lateral");
}
