// test_sim_lockstep.cpp - the simulation closed around the four in-process joint boards (the real
// firmware application, float backend) in lockstep, a CanMaster holding the arms: runs are
// deterministic to the byte, the boards come up ENABLED and the SEA arms hold their posture.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "check.hpp"
#include "wb/sim/simulator.hpp"
#include "wb/trial/lockstep.hpp"

using namespace wb::sim;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

struct Result {
    double worst_after_settle = 0;  // max |q - target| over nodes, t >= 0.3 s
    double final_error = 0;         // at the end
    std::array<double, kNumNodes> final_dev{};  // q - q_hold at the end, per node
    double final_trunk_pitch = 0;
    int enabled_ticks = 0, ticks = 0;
    bool telemetry_ok = true;
    bool fallen = false;
};

// 2 s standing with a 30 N x 0.2 s shoulder push at 1 s (the arms swing with the trunk).
Result run(const std::string& trajectory) {
    ScenarioConfig c;
    PushConfig p;
    p.start = 1.0;
    p.duration = 0.2;
    p.magnitude = 30.0;
    c.pushes.push_back(p);
    Simulator sim(c);
    const std::vector<int> nodes = {1, 2, 3, 4};
    wb::InprocBoards boards(nodes);
    wb::CanMaster master(boards.open_robot_endpoint(), nodes);
    wb::trial::ArmHold hold;
    wb::trial::Lockstep loop(sim, boards, master, hold);
    wb::trial::TrajectoryWriter out(trajectory, sim);
    out.on_step(sim);
    std::array<int, kNumNodes> nj{};
    for (int k = 0; k < kNumNodes; ++k)
        while (sim.joint_names()[nj[k]] != node_joint_name(k + 1)) ++nj[k];
    Result r;
    while (sim.time() < 2.0 - 1e-9) {
        loop.tick();
        out.on_step(sim);
        ++r.ticks;
        bool all = true;
        for (const wb::JointCommand& cmd : loop.last_commands())
            all = all && cmd.state == static_cast<int>(wb::BoardState::Enabled);
        r.enabled_ticks += all;
        if (sim.time() < 0.3) continue;
        const RobotTruth t = sim.truth();
        double err = 0;
        for (int k = 0; k < kNumNodes; ++k)
            err = std::max(err, std::fabs(t.q[nj[k]] - loop.hold_target(k + 1)));
        r.worst_after_settle = std::max(r.worst_after_settle, err);
        r.final_error = err;
        for (int k = 0; k < kNumNodes; ++k) r.final_dev[k] = t.q[nj[k]] - loop.hold_target(k + 1);
        r.final_trunk_pitch = body_pitch(t.trunk.linear());
        if (sim.steps() % 500 == 0) {
            std::printf("  t %.1f s: q - q_hold", sim.time());
            for (int k = 0; k < kNumNodes; ++k)
                std::printf(" %+.4f", t.q[nj[k]] - loop.hold_target(k + 1));
            std::printf(" (trunk pitch %+.4f)\n", body_pitch(t.trunk.linear()));
        }
    }
    for (int n : nodes) {
        const wb::JointTelemetry& tl = master.telemetry(n);
        // The board's own view of the link angle (TELEM_A) agrees with the sim's target.
        r.telemetry_ok = r.telemetry_ok && tl.count > 100 &&
                         std::fabs(tl.q - loop.hold_target(n)) < 0.02 &&
                         !master.health(n).missing;
    }
    r.fallen = sim.fall().fallen;
    std::printf("  worst |q - q_hold| after 0.3 s %.4f rad, final %.5f rad, enabled %d of %d ticks\n",
                r.worst_after_settle, r.final_error, r.enabled_ticks, r.ticks);
    std::fflush(stdout);
    return r;
}

std::string tmp(const char* tag) {
    return "/tmp/wb_sim_lockstep_" + std::to_string(getpid()) + "_" + tag + ".csv";
}

const Result& first_run() {
    static const Result r = run(tmp("a"));
    return r;
}

// Two 2 s runs (same process, one after the other) write byte-identical trajectory files.
void deterministic() {
    first_run();
    run(tmp("b"));
    const std::string a = slurp(tmp("a")), b = slurp(tmp("b"));
    CHECK(!a.empty());
    CHECK(a == b);
    // 201 rows (t = 0, 0.01, ..., 2.00) + header; 9 + 23 + 6 columns.
    int lines = 0;
    for (char ch : a) lines += ch == '\n';
    CHECK(lines == 202);
    const std::string header = a.substr(0, a.find('\n'));
    int cols = 1;
    for (char ch : header) cols += ch == ',';
    CHECK(cols == 38);
    std::remove(tmp("b").c_str());
}

// The boards are enabled by the master at tick 20 and stay ENABLED; with the hold setpoint
// (k_qi 10 Nm/rad -> k_q 9.2 Nm/rad) the four SEA joints stay within 0.03 rad of the posture
// through the push; the master's telemetry sees the same angles. At rest the elbows (forearm
// COM on the axis: no gravity load) sit within 2 mrad of the hold; the shoulders sag toward the
// gravity vertical, which is the trunk's lean back (-0.031 rad) away from the hold: a limp arm
// would hang at +0.031, the held one stays below 0.7 of that (measured +0.0175).
void arms_hold_posture() {
    const Result& r = first_run();
    CHECK(!r.fallen);
    CHECK(r.enabled_ticks >= r.ticks - 25);
    CHECK_LE(r.worst_after_settle, 0.03);
    const double lean = -r.final_trunk_pitch;
    CHECK(lean > 0.01);
    for (int node : {2, 4}) CHECK_LE(std::fabs(r.final_dev[node - 1]), 0.002);
    for (int node : {1, 3}) {
        CHECK(r.final_dev[node - 1] > 0);
        CHECK_LE(r.final_dev[node - 1], 0.7 * lean);
    }
    CHECK(r.telemetry_ok);
    std::remove(tmp("a").c_str());
}

}  // namespace

int main() {
    RUN(deterministic);
    RUN(arms_hold_posture);
    return check::summary("sim_lockstep");
}
