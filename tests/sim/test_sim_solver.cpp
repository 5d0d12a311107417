// test_sim_solver.cpp - the default configuration (rigid held joints, dWorldStep) against the
// reference (all 23 joints live, dWorldStep) on the standing and push scenarios of sim_stand /
// sim_push, arms held by the PD stand-in; lazy drive bounds against eager ones; and the
// QuickStep option's determinism. Each run is sampled
// every 10 ms; the test states and checks the worst difference of each quantity. Foot forces are
// compared as 0.1 s means in the standing phases (before the push, and the last 0.5 s): the heel
// strike of the rebound (a 0.66 kN spike of a few ms at 0.85 s) makes sample-wise peaks
// meaningless, and QuickStep's per-step contact forces scatter about the exact mean (std 9 N).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "check.hpp"
#include "push_at_half_second.hpp"
#include "wb/sim/pd_standin.hpp"
#include "wb/sim/simulator.hpp"

using namespace wb::sim;

namespace {

struct Sample {
    double pelvis_pitch, trunk_pitch, com_x, com_z, feet_fz;
    std::array<double, kNumNodes> node_q;
};

struct Run {
    std::vector<Sample> s;
    FallStatus fall;
    uint64_t bound_redos = 0;
};

ScenarioConfig reference() {
    ScenarioConfig c;
    c.solver.stepper = Stepper::Dantzig;
    c.solver.rigid_joints.clear();
    c.solver.lazy_drive_bounds = false;  // the plain LCP, every bound in it
    return c;
}

ScenarioConfig eager_bounds() {
    ScenarioConfig c;
    c.solver.lazy_drive_bounds = false;
    return c;
}

Run run(ScenarioConfig c, double push_n, double seconds,
        PushPoint point = PushPoint::BothShoulders, bool through_fall = false) {
    add_push_at_half_second(c, push_n, point);
    Simulator sim(c);
    PdStandIn arms(c.sea, 20.0, 1.0, c.step);
    std::array<int, kNumNodes> nj{};
    for (int k = 0; k < kNumNodes; ++k)
        while (sim.joint_names()[nj[k]] != node_joint_name(k + 1)) ++nj[k];
    Run r;
    while (sim.time() < seconds - 1e-9 && (through_fall || !sim.fall().fallen)) {
        arms.step(sim);
        sim.step();
        if (sim.steps() % 10) continue;
        const RobotTruth t = sim.truth();
        Sample m{};
        m.pelvis_pitch = t.pelvis_pitch;
        m.trunk_pitch = body_pitch(t.trunk.linear());
        m.com_x = t.com.x();
        m.com_z = t.com.z();
        m.feet_fz = t.contacts.floor[static_cast<int>(Part::RightFoot)].z() +
                    t.contacts.floor[static_cast<int>(Part::LeftFoot)].z();
        for (int k = 0; k < kNumNodes; ++k) m.node_q[k] = t.q[nj[k]];
        r.s.push_back(m);
    }
    r.fall = sim.fall();
    r.bound_redos = sim.bound_redos();
    return r;
}

struct Diff {
    double pitch = 0, trunk = 0, com_x = 0, com_z = 0, fz = 0, arm = 0;
};

Diff compare(const Run& a, const Run& b, const char* what) {
    Diff d;
    const size_t n = std::min(a.s.size(), b.s.size());
    for (size_t i = 0; i < n; ++i) {
        const Sample &x = a.s[i], &y = b.s[i];
        d.pitch = std::max(d.pitch, std::fabs(x.pelvis_pitch - y.pelvis_pitch));
        d.trunk = std::max(d.trunk, std::fabs(x.trunk_pitch - y.trunk_pitch));
        d.com_x = std::max(d.com_x, std::fabs(x.com_x - y.com_x));
        d.com_z = std::max(d.com_z, std::fabs(x.com_z - y.com_z));
        const double t = 0.01 * static_cast<double>(i + 1);
        if (((t > 0.39 && t < 0.5) || t > 0.01 * static_cast<double>(n) - 0.5) && i >= 9) {
            double mx = 0, my = 0;  // 0.1 s means (10 samples)
            for (size_t k = i - 9; k <= i; ++k) mx += a.s[k].feet_fz, my += b.s[k].feet_fz;
            d.fz = std::max(d.fz, std::fabs(mx - my) / 10);
        }
        for (int k = 0; k < kNumNodes; ++k)
            d.arm = std::max(d.arm, std::fabs(x.node_q[k] - y.node_q[k]));
    }
    std::printf("  %-28s max |diff| over %zu samples: pelvis pitch %.2e rad, trunk pitch %.2e rad,"
                " CoM x %.2e m, CoM z %.2e m, feet Fz (standing) %.2f N, arm q %.2e rad\n",
                what, n, d.pitch, d.trunk, d.com_x, d.com_z, d.fz, d.arm);
    return d;
}

// Worst differences allowed against the reference, both-shoulder push (measured: pitch 3e-7 rad,
// CoM 1.5e-7 m, arm 9e-6 rad, foot force 0.02 N).
void check_tight(const Diff& d) {
    CHECK_LE(d.pitch, 1e-5);
    CHECK_LE(d.trunk, 1e-5);
    CHECK_LE(d.com_x, 1e-5);
    CHECK_LE(d.com_z, 1e-5);
    CHECK_LE(d.fz, 0.001 * 28.36 * 9.81);
    CHECK_LE(d.arm, 1e-4);
}

// A 40 N x 0.2 s push (8 Ns, rejected) at both shoulders after 0.5 s of standing, 2.5 s in all:
// the rigid joints see no load that moves them (sagittal, symmetric), so the default model
// matches the 23-joint one to round-off level. Peak trunk pitch excursion 0.046 rad.
void push_trajectory_matches() {
    const double push = 40, secs = 2.5;
    const Run ref = run(reference(), push, secs);
    const Run rig = run(ScenarioConfig{}, push, secs);
    double peak = 0;
    for (const Sample& m : ref.s) peak = std::max(peak, std::fabs(m.trunk_pitch - ref.s[0].trunk_pitch));
    std::printf("  reference: peak trunk pitch excursion %.3f rad\n", peak);
    CHECK(ref.s.size() == rig.s.size());
    CHECK(!ref.fall.fallen && !rig.fall.fallen);
    check_tight(compare(ref, rig, "rigid held joints"));
}

// The one-shoulder push loads the rigid waist roll/yaw and shoulder roll/yaw asymmetrically (the
// weakest case for making them rigid): 40 N at the right shoulder, 1.5 s. Measured: pitch
// 4e-5 rad, CoM 2e-5 m, arm joints 2.2 mrad (the arms swing with the trunk's yaw, which the
// rigid waist yaw no longer has).
void one_shoulder_push_matches() {
    const Run ref = run(reference(), 40, 1.5, PushPoint::RightShoulder);
    const Run rig = run(ScenarioConfig{}, 40, 1.5, PushPoint::RightShoulder);
    CHECK(!ref.fall.fallen && !rig.fall.fallen);
    const Diff d = compare(ref, rig, "one shoulder, rigid joints");
    CHECK_LE(d.pitch, 2e-4);
    CHECK_LE(d.trunk, 2e-4);
    CHECK_LE(d.com_x, 1e-4);
    CHECK_LE(d.com_z, 1e-4);
    CHECK_LE(d.fz, 0.01 * 28.36 * 9.81);
    CHECK_LE(d.arm, 0.004);
}

// The strong push of sim_push (150 N x 0.2 s toward the wall): both fall on the wall, within
// 2 ms.
void strong_push_same_outcome() {
    const Run ref = run(reference(), 150, 2.0);
    const Run fast = run(ScenarioConfig{}, 150, 2.0);
    std::printf("  reference: %s at %.3f s; rigid joints: %s at %.3f s\n", ref.fall.reason.c_str(),
                ref.fall.time, fast.fall.reason.c_str(), fast.fall.time);
    CHECK(ref.fall.fallen && fast.fall.fallen);
    CHECK(ref.fall.reason == fast.fall.reason);
    CHECK_NEAR(fast.fall.time, ref.fall.time, 0.002);
}

// Lazy drive bounds (the default: each step first without the leg/waist drives' 50 Nm bounds,
// again with them only if a drive ended beyond its bound) against the same model with the
// bounds in every step. The pushes of 40 N never reach a bound (no step redone): the same LCP
// solution, measured < 3e-15 rad / m (allowed 1e-9). The 150 N push up to the fall: the same
// (measured < 1e-15), the same fall at the same step. Past the fall the trunk slides on the
// wall with its friction on the pyramid's edge, where ODE's Dantzig result depends on the
// pivot order of the bounded rows (its friction bound follows the normal force as pivoted), so
// leaving the drive bounds out of the first solve changes it by round-off-seeded amounts, and
// a drive (WaistLat) reaches its bound: 8 steps redone, the two runs within 4e-5 rad of
// pelvis pitch, 1.2e-4 rad of trunk pitch, 2.3e-5 m of CoM over 1.25 s (allowed 1e-3).
void lazy_bounds_match_eager() {
    for (PushPoint point : {PushPoint::BothShoulders, PushPoint::RightShoulder}) {
        const Run eager = run(eager_bounds(), 40, 2.0, point);
        const Run lazy = run(ScenarioConfig{}, 40, 2.0, point);
        CHECK(lazy.bound_redos == 0 && eager.bound_redos == 0);
        const Diff d = compare(eager, lazy, to_string(point));
        CHECK_LE(d.pitch, 1e-9);
        CHECK_LE(d.trunk, 1e-9);
        CHECK_LE(d.com_x, 1e-9);
        CHECK_LE(d.com_z, 1e-9);
        CHECK_LE(d.arm, 1e-9);
        CHECK_LE(d.fz, 1e-6);
    }
    {
        const Run eager = run(eager_bounds(), 150, 2.0);
        const Run lazy = run(ScenarioConfig{}, 150, 2.0);
        std::printf("  150 N: eager %s at %.3f s, lazy %s at %.3f s\n", eager.fall.reason.c_str(),
                    eager.fall.time, lazy.fall.reason.c_str(), lazy.fall.time);
        const Diff d = compare(eager, lazy, "150 N to the fall");
        CHECK(lazy.fall.fallen && eager.fall.fallen);
        CHECK(lazy.fall.reason == eager.fall.reason);
        CHECK(lazy.fall.time == eager.fall.time);
        CHECK_LE(d.pitch, 1e-9);
        CHECK_LE(d.trunk, 1e-9);
        CHECK_LE(d.com_x, 1e-9);
        CHECK_LE(d.com_z, 1e-9);
        CHECK_LE(d.arm, 1e-9);
    }
    // On past the fall (the trunk on the wall, 1.25 s in all), where a bound binds.
    const Run eager = run(eager_bounds(), 150, 1.25, PushPoint::BothShoulders, true);
    const Run lazy = run(ScenarioConfig{}, 150, 1.25, PushPoint::BothShoulders, true);
    std::printf("  150 N past the fall: %llu steps redone with the bounds\n",
                static_cast<unsigned long long>(lazy.bound_redos));
    const Diff d = compare(eager, lazy, "150 N past the fall");
    CHECK(lazy.bound_redos > 0);
    CHECK_LE(d.pitch, 1e-3);
    CHECK_LE(d.trunk, 1e-3);
    CHECK_LE(d.com_x, 1e-3);
    CHECK_LE(d.com_z, 1e-3);
    CHECK_LE(d.arm, 1e-3);
}

// The QuickStep option: two runs in one process are identical (its random row order is seeded
// per step from the config seed, not left to whatever ran before), and a run with another
// Simulator stepped in between changes nothing.
void quickstep_deterministic() {
    ScenarioConfig q;
    q.solver.stepper = Stepper::Quick;
    const Run a = run(q, 40, 0.8);
    run(q, 0, 0.3);
    const Run b = run(q, 40, 0.8);
    bool same = a.s.size() == b.s.size();
    for (size_t i = 0; same && i < a.s.size(); ++i)
        same = a.s[i].pelvis_pitch == b.s[i].pelvis_pitch && a.s[i].com_x == b.s[i].com_x &&
               a.s[i].node_q == b.s[i].node_q;
    CHECK(same);
}

// Only constant-setpoint joints may be rigid: an SEA node, a joint the stabilizer moves, or an
// unknown name is refused before anything is built.
void rigid_joint_validation() {
    for (const char* bad : {"RElbj", "LShSag", "RKneeSag", "LAnkLat", "WaistLatt"}) {
        ScenarioConfig c;
        c.solver.rigid_joints.push_back(bad);
        bool threw = false;
        try {
            Simulator sim(c);
        } catch (const std::invalid_argument&) {
            threw = true;
        }
        if (!threw) std::printf("  %s accepted as rigid\n", bad);
        CHECK(threw);
    }
}

}  // namespace

int main() {
    RUN(push_trajectory_matches);
    RUN(one_shoulder_push_matches);
    RUN(strong_push_same_outcome);
    RUN(lazy_bounds_match_eager);
    RUN(quickstep_deterministic);
    RUN(rigid_joint_validation);
    return check::summary("sim_solver");
}
