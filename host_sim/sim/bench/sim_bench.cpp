// sim_bench.cpp - simulated seconds per wall-clock second of a standing + push trial, no
// boards (arm torques from the in-process PD stand-in), printed as one JSON object.
//   sim-bench [seconds=5] [push_N=40]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "wb/sim/pd_standin.hpp"
#include "wb/sim/simulator.hpp"

int main(int argc, char** argv) {
    using namespace wb::sim;
    const double seconds = argc > 1 ? std::atof(argv[1]) : 5.0;
    ScenarioConfig c;
    c.duration = seconds;
    PushConfig p;
    p.start = 1.0;
    p.duration = 0.2;
    p.magnitude = argc > 2 ? std::atof(argv[2]) : 40.0;
    c.pushes.push_back(p);

    const auto t0 = std::chrono::steady_clock::now();
    Simulator sim(c);
    PdStandIn arms(c.sea, 20.0, 1.0, c.step);
    const auto t1 = std::chrono::steady_clock::now();
    while (sim.time() < seconds - 1e-9) {
        arms.step(sim);
        sim.step();
    }
    const auto t2 = std::chrono::steady_clock::now();
    const double build = std::chrono::duration<double>(t1 - t0).count();
    const double wall = std::chrono::duration<double>(t2 - t1).count();
    const RobotTruth t = sim.truth();
    std::printf("{\"sim_seconds\": %.3f, \"wall_seconds\": %.4f, \"realtime_factor\": %.3f, "
                "\"us_per_step\": %.1f, \"steps\": %llu, \"build_seconds\": %.4f, "
                "\"push_N\": %.1f, \"fallen\": %s, \"final_pelvis_pitch\": %.5f}\n",
                sim.time(), wall, sim.time() / wall, 1e6 * wall / static_cast<double>(sim.steps()),
                static_cast<unsigned long long>(sim.steps()), build, p.magnitude,
                t.fall.fallen ? "true" : "false", t.pelvis_pitch);
    return 0;
}
