// test_sim_sea.cpp - the SEA arm emulation: static deflection with the link blocked, encoder
// convention, limits, and stability of the implicit spring on the light forearm link.
#include <cmath>
#include <cstdio>

#include "check.hpp"
#include "wb/sim/sea.hpp"
#include "wb/sim/simulator.hpp"

using namespace wb::sim;

namespace {

ScenarioConfig arm_rig() {
    ScenarioConfig c;
    c.fixed_base = true;  // the arms only: pelvis welded to the world
    c.wall.enabled = false;
    return c;
}

double deflection(const SimState& s, const SeaConfig& c, int node) {
    const NodeSense& n = s.node[node - 1];
    return counts_to_angle(n.motor_counts, c.motor_counts_per_rev, c.motor_offset) -
           counts_to_angle(n.link_counts, c.link_counts_per_rev, c.link_offset);
}

// Link blocked, tau_m = 6 Nm: the motor winds the spring until k (th - q) = 6 Nm, i.e.
// 6 / 120 = 0.05 rad, read from the raw encoder counts as a board would.
void static_deflection() {
    ScenarioConfig c = arm_rig();
    Simulator sim(c);
    for (int node = 1; node <= kNumNodes; ++node) {
        sim.block_node(node);
        sim.set_motor_torque(node, 6.0);
    }
    // Blocked link: I s^2 + D s + k = 0 has its slow pole at 4.83 1/s (tau 0.21 s); 1.5 s
    // leaves e^-7 of the initial error, far inside 1 %.
    for (int i = 0; i < 1500; ++i) sim.step();
    const double want = 6.0 / c.sea.spring_stiffness;  // 0.05 rad
    for (int node = 1; node <= kNumNodes; ++node) {
        CHECK_NEAR(deflection(sim.sense(), c.sea, node), want, 0.01 * want);
        // The spring torque reported as ground truth is the commanded 6 Nm.
        const RobotTruth t = sim.truth();
        int j = 0;
        while (sim.joint_names()[j] != node_joint_name(node)) ++j;
        CHECK_NEAR(t.tau[j], 6.0, 0.06);
    }
}

// Encoders: counts follow q = 2 pi (counts - offset) / counts_per_rev exactly.
void encoder_convention() {
    SeaConfig c;
    CHECK(angle_to_counts(2 * M_PI, c.link_counts_per_rev, 0) == (1 << 18));
    CHECK(angle_to_counts(-M_PI, c.motor_counts_per_rev, 0) == -(1 << 14) * 50);
    CHECK(angle_to_counts(0.0, 1000, 17) == 17);
    CHECK_NEAR(counts_to_angle(angle_to_counts(0.3, c.link_counts_per_rev, 5),
                               c.link_counts_per_rev, 5),
               0.3, M_PI / (1 << 18));
    ScenarioConfig sc = arm_rig();
    Simulator sim(sc);
    const RobotTruth t = sim.truth();
    const SimState s = sim.sense();
    for (int node = 1; node <= kNumNodes; ++node) {
        int j = 0;
        while (sim.joint_names()[j] != node_joint_name(node)) ++j;
        CHECK(s.node[node - 1].link_counts == angle_to_counts(t.q[j], sc.sea.link_counts_per_rev, 0));
    }
    // The elbow starts at -0.1 rad: flexion is negative in the URDF.
    CHECK(s.node[1].link_counts < 0);
}

// Torque command bounded by the limit; a NaN command is no torque.
void command_limits() {
    SeaConfig c;
    SeaActuator a(c, 0.0);
    a.command(1e3);
    CHECK_NEAR(a.commanded(), c.torque_limit, 0);
    a.command(-1e3);
    CHECK_NEAR(a.commanded(), -c.torque_limit, 0);
    a.command(std::nan(""));
    CHECK_NEAR(a.commanded(), 0, 0);
    // Unloaded motor at full torque: the drive damping alone caps the speed at
    // tau_max / D = 50 / 25.5 = 1.96 rad/s, below the URDF's 4 rad/s.
    auto top_speed = [](const SeaConfig& sc) {
        SeaActuator m(sc, 0.0);
        m.command(sc.torque_limit);
        double w = 0;
        for (int i = 0; i < 5000; ++i) {
            m.advance(m.theta(), m.omega(), 0.001, 0);  // link following: no spring load
            w = std::max(w, std::fabs(m.omega()));
        }
        return w;
    };
    // (The link here lags the motor by one step, so the spring adds h k: tau / (D + h k).)
    CHECK_NEAR(top_speed(c), c.torque_limit / (c.drive_damping + 0.001 * c.spring_stiffness),
               1e-9);
    // A speed limit below that binds exactly.
    SeaConfig slow = c;
    slow.speed_limit = 1.0;
    CHECK_NEAR(top_speed(slow), 1.0, 1e-12);
}

// Stability: the free arms under a torque step and then a release ring down instead of
// growing, at the 1 ms step (forearm link: sqrt(k/I) h = 0.66, near an explicit scheme's
// margin): the peak joint speed in the last 0.5 s is a small fraction of the first 0.5 s's.
void free_arm_stable() {
    ScenarioConfig c = arm_rig();
    Simulator sim(c);
    for (int node = 1; node <= kNumNodes; ++node) sim.set_motor_torque(node, node % 2 ? -3.0 : -2.0);
    for (int i = 0; i < 300; ++i) sim.step();
    for (int node = 1; node <= kNumNodes; ++node) sim.set_motor_torque(node, 0.0);
    double early = 0, late = 0;
    bool finite = true;
    for (int i = 0; i < 1500; ++i) {
        sim.step();
        for (double v : sim.truth().qd) {
            finite = finite && std::isfinite(v);
            (i < 500 ? early : late) = std::max(i < 500 ? early : late, std::fabs(v));
        }
    }
    std::printf("  peak joint speed: first 0.5 s %.3g rad/s, last 0.5 s %.3g rad/s\n", early,
                late);
    CHECK(finite);
    CHECK(early > 0.05);  // it moved
    CHECK_LE(late, 0.2 * early);
}

}  // namespace

int main() {
    RUN(static_deflection);
    RUN(encoder_convention);
    RUN(command_limits);
    RUN(free_arm_stable);
    return check::summary("sim_sea");
}
