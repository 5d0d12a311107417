// test_sim_push.cpp - the lower-body stabilizer against pushes at the shoulders (arms held by
// the PD stand-in, no arm reaction): a weak push is rejected, a strong one toward the wall
// ends in a fall (fall.hpp criterion), and without the wall the same push tips the robot over.
#include <cstdio>

#include "check.hpp"
#include "wb/sim/pd_standin.hpp"
#include "wb/sim/simulator.hpp"

using namespace wb::sim;

namespace {

struct Outcome {
    double max_pitch = 0, final_pitch = 0, max_com_dx = 0;
    FallStatus fall;
};

Outcome run(ScenarioConfig c, double magnitude, double seconds) {
    PushConfig p;
    p.start = 0.5;
    p.duration = 0.2;
    p.magnitude = magnitude;
    p.point = PushPoint::BothShoulders;
    c.pushes.push_back(p);
    Simulator sim(c);
    PdStandIn arms(c.sea, 20.0, 1.0, c.step);
    Outcome o;
    double x0 = 0, pitch0 = 0;
    while (sim.time() < seconds - 1e-9) {
        arms.step(sim);
        sim.step();
        const RobotTruth t = sim.truth();
        if (std::fabs(sim.time() - p.start) < 0.5e-3) x0 = t.com.x(), pitch0 = t.pelvis_pitch;
        if (sim.time() > p.start) {
            o.max_pitch = std::max(o.max_pitch, t.pelvis_pitch - pitch0);
            o.max_com_dx = std::max(o.max_com_dx, t.com.x() - x0);
            o.final_pitch = t.pelvis_pitch - pitch0;
        }
        if (sim.fall().fallen) break;
    }
    o.fall = sim.fall();
    std::printf("  push %.0f N x 0.2 s: max pitch %+.3f rad, max CoM dx %.3f m, final pitch %+.4f,"
                " fallen %d (%s at %.3f s)\n",
                magnitude, o.max_pitch, o.max_com_dx, o.final_pitch, o.fall.fallen,
                o.fall.reason.c_str(), o.fall.time);
    return o;
}

// 30 N for 0.2 s (6 Ns): the trunk moves, returns within 0.01 rad of its pre-push pitch by
// 2.5 s after the push, and nothing falls.
void weak_push_rejected() {
    const Outcome o = run(ScenarioConfig{}, 30.0, 3.0);
    CHECK(!o.fall.fallen);
    CHECK(o.max_com_dx > 0.005);  // it was a real push
    CHECK_LE(std::fabs(o.final_pitch), 0.01);
    CHECK_LE(o.max_pitch, 0.1);
}

// 150 N for 0.2 s (30 Ns) toward the wall at L = 0.3 m: the trunk reaches the wall.
void strong_push_falls_on_wall() {
    const Outcome o = run(ScenarioConfig{}, 150.0, 2.0);
    CHECK(o.fall.fallen);
    CHECK(o.fall.reason == "trunk touches the wall");
}

// The same push with no wall: the stabilizer alone does not stop it; the pelvis pitch passes
// 0.7 rad.
void strong_push_no_wall_tips_over() {
    ScenarioConfig c;
    c.wall.enabled = false;
    const Outcome o = run(c, 150.0, 2.0);
    CHECK(o.fall.fallen);
    CHECK(o.fall.reason == "pelvis pitch above limit");
}

}  // namespace

int main() {
    RUN(weak_push_rejected);
    RUN(strong_push_falls_on_wall);
    RUN(strong_push_no_wall_tips_over);
    return check::summary("sim_push");
}
