// sim_bench.cpp - simulated seconds per wall-clock second of a standing + push trial, no
// boards (arm torques from the in-process PD stand-in), printed as one JSON object.
//   sim-bench [seconds=5] [push_N=40] [stepper=dantzig|quick] [reduced|full] [iterations] [sor]
// "full": every joint live (no rigid held joints), the 23-joint model; iterations: QuickStep
// sweeps (default: the config's).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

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
    if (argc > 3)
        c.solver.stepper = std::strcmp(argv[3], "quick") == 0 ? Stepper::Quick : Stepper::Dantzig;
    if (argc > 4 && std::strcmp(argv[4], "full") == 0) c.solver.rigid_joints.clear();
    if (argc > 5) c.solver.quick_iterations = std::atoi(argv[5]);
    if (argc > 6) c.solver.quick_sor = std::atof(argv[6]);

    const auto t0 = std::chrono::steady_clock::now();
    Simulator sim(c);
    PdStandIn arms(c.sea, 20.0, 1.0, c.step);
    const auto t1 = std::chrono::steady_clock::now();
    // CPU time too: on the shared machine wall time also counts other people's builds.
    auto cpu = [] {
        timespec ts;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
    };
    const double c1 = cpu();
    while (sim.time() < seconds - 1e-9) {
        arms.step(sim);
        sim.step();
    }
    const auto t2 = std::chrono::steady_clock::now();
    const double cpu_s = cpu() - c1;
    const double build = std::chrono::duration<double>(t1 - t0).count();
    const double wall = std::chrono::duration<double>(t2 - t1).count();
    const RobotTruth t = sim.truth();
    std::printf("{\"sim_seconds\": %.3f, \"wall_seconds\": %.4f, \"realtime_factor\": %.3f, "
                "\"us_per_step\": %.1f, \"cpu_seconds\": %.4f, \"realtime_factor_cpu\": %.3f, "
                "\"steps\": %llu, \"build_seconds\": %.4f, "
                "\"push_N\": %.1f, \"stepper\": \"%s\", \"quick_iterations\": %d, "
                "\"rigid_joints\": %zu, \"fallen\": %s, \"final_pelvis_pitch\": %.5f}\n",
                sim.time(), wall, sim.time() / wall, 1e6 * wall / static_cast<double>(sim.steps()), cpu_s,
                sim.time() / cpu_s,
                static_cast<unsigned long long>(sim.steps()), build, p.magnitude,
                to_string(c.solver.stepper), c.solver.quick_iterations, c.solver.rigid_joints.size(),
                t.fall.fallen ? "true" : "false", t.pelvis_pitch);
    return 0;
}
