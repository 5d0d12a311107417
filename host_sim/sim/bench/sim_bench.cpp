// sim_bench.cpp - simulated seconds per wall-clock second of a standing + push trial, no
// boards (arm torques from the in-process PD stand-in), printed as JSON.
//   sim-bench [seconds=5] [push_N=40] [--rounds N=5]
//       the default configuration (TreeStep) against the old one ("before": dWorldStep, the
//       default until issue #20, same model, lazy drive bounds), alternating, N rounds each in
//       this one process: one JSON line per run, then a summary line with the best (fastest)
//       and the median of each (us a step, real-time factor, wall and CPU), their ratios, the
//       LCP solves a step, and the end-state difference of the two (the machine is shared and
//       noisy: other load only ever slows a run, so the best is the steadiest figure; only
//       figures of one run compare).
//   sim-bench seconds push_N stepper=tree|dantzig|quick [reduced|full] [iterations] [sor] [lazy|eager]
//       one run of the given configuration. "full": every joint live (no rigid held joints),
//       the 23-joint model; iterations, sor: QuickStep's; lazy|eager: lazy_drive_bounds.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "wb/sim/pd_standin.hpp"
#include "wb/sim/simulator.hpp"
#include "wb/trial/cli.hpp"

using namespace wb::sim;

namespace {

struct Result {
    double wall = 0, cpu = 0, sim = 0, pelvis_pitch = 0;
    uint64_t steps = 0, redos = 0, solves = 0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    bool fallen = false;
};

// CPU time too: on the shared machine wall time also counts other people's builds.
double cpu_now() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

Result run(const ScenarioConfig& c) {
    Simulator sim(c);
    PdStandIn arms(c.sea, 20.0, 1.0, c.step);
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = cpu_now();
    while (sim.time() < c.duration - 1e-9) {
        arms.step(sim);
        sim.step();
    }
    Result r;
    r.cpu = cpu_now() - c1;
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    r.sim = sim.time();
    r.steps = sim.steps();
    r.redos = sim.bound_redos();
    r.solves = sim.lcp_solves();
    const RobotTruth t = sim.truth();
    r.pelvis_pitch = t.pelvis_pitch;
    r.com = t.com;
    r.fallen = t.fall.fallen;
    return r;
}

void print(const char* name, const ScenarioConfig& c, const Result& r) {
    std::printf("{\"config\": \"%s\", \"sim_seconds\": %.3f, \"wall_seconds\": %.4f, "
                "\"realtime_factor\": %.3f, \"us_per_step\": %.1f, \"cpu_seconds\": %.4f, "
                "\"realtime_factor_cpu\": %.3f, \"steps\": %llu, \"stepper\": \"%s\", "
                "\"quick_iterations\": %d, \"rigid_joints\": %zu, \"lazy_drive_bounds\": %s, "
                "\"bound_redos\": %llu, \"lcp_solves_per_step\": %.3f, \"fallen\": %s, "
                "\"final_pelvis_pitch\": %.9f}\n",
                name, r.sim, r.wall, r.sim / r.wall, 1e6 * r.wall / static_cast<double>(r.steps),
                r.cpu, r.sim / r.cpu, static_cast<unsigned long long>(r.steps),
                to_string(c.solver.stepper), c.solver.quick_iterations,
                c.solver.rigid_joints.size(), c.solver.lazy_drive_bounds ? "true" : "false",
                static_cast<unsigned long long>(r.redos),
                static_cast<double>(r.solves) / static_cast<double>(r.steps),
                r.fallen ? "true" : "false",
                r.pelvis_pitch);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    ScenarioConfig c;
    c.duration = 5.0;
    PushConfig p;
    p.start = 1.0;
    p.duration = 0.2;
    p.magnitude = 40.0;
    std::string stepper, model = "reduced", bounds = "lazy";
    CLI::App app("Simulated seconds per wall-clock second of a standing + push trial, no boards (PD\n"
                 "stand-in arms), as JSON lines. Without STEPPER: the default configuration\n"
                 "against the old one (lazy_drive_bounds off), 5 rounds each, then a summary\n"
                 "line. With STEPPER: one run of the configuration given.\n",
                 "sim-bench");
    wb::trial::set_help(app,
                        "usage: sim-bench [SECONDS [PUSH_N [STEPPER [MODEL [ITERATIONS [SOR "
                        "[BOUNDS]]]]]]]",
                        "Exit status: 0 done, 2 usage error.");
    wb::trial::add_number(app, "seconds", &c.duration, "simulated seconds of the trial")
        ->check(wb::trial::number_in(0, 3600, true));
    wb::trial::add_number(app, "push_N", &p.magnitude, "push at 1 s for 0.2 s [N]")
        ->check(wb::trial::number_in(0, 1e4));
    CLI::Option* one_run =
        app.add_option("stepper", stepper, "one run with this ODE stepper")
            ->check(CLI::IsMember({"dantzig", "quick", "tree"}));
    app.add_option("model", model, "full: every joint live (the 23-joint model)")
        ->check(CLI::IsMember({"reduced", "full"}))
        ->capture_default_str();
    wb::trial::add_integer(app, "iterations", &c.solver.quick_iterations, 1, 100000,
                           "QuickStep's iterations");
    wb::trial::add_number(app, "sor", &c.solver.quick_sor, "QuickStep's over-relaxation")
        ->check(wb::trial::number_in(0, 2, true));
    app.add_option("bounds", bounds, "lazy_drive_bounds on (lazy) or off (eager)")
        ->check(CLI::IsMember({"lazy", "eager"}))
        ->capture_default_str();
    int rounds = 5;
    wb::trial::add_integer(app, "--rounds", &rounds, 1, 1000,
                           "rounds of the default against the old setting (without STEPPER)");
    wb::trial::parse_or_exit(app, argc, argv);
    c.pushes.push_back(p);

    if (one_run->count()) {  // one run of the configuration given
        c.solver.stepper = stepper == "quick"  ? Stepper::Quick
                           : stepper == "tree" ? Stepper::Tree
                                               : Stepper::Dantzig;
        if (model == "full") c.solver.rigid_joints.clear();
        c.solver.lazy_drive_bounds = bounds != "eager";
        print("given", c, run(c));
        return 0;
    }

    // The default against the old setting, interleaved so that both see the same load.
    ScenarioConfig old = c;
    old.solver.stepper = Stepper::Dantzig;
    std::vector<double> wall_new, wall_old, cpu_new, cpu_old;
    Result last_new, last_old;
    for (int i = 0; i < rounds; ++i) {
        last_old = run(old);
        print("old", old, last_old);
        last_new = run(c);
        print("default", c, last_new);
        wall_old.push_back(last_old.wall);
        cpu_old.push_back(last_old.cpu);
        wall_new.push_back(last_new.wall);
        cpu_new.push_back(last_new.cpu);
    }
    const double s = last_new.sim, steps = static_cast<double>(last_new.steps);
    auto best = [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); };
    const double rt_new = s / best(wall_new), rt_old = s / best(wall_old);
    const double rtc_new = s / best(cpu_new), rtc_old = s / best(cpu_old);
    const double rtm_new = s / median(wall_new), rtm_old = s / median(wall_old);
    // Same physics: the two end states (same trial) side by side.
    const double dpitch = std::fabs(last_new.pelvis_pitch - last_old.pelvis_pitch);
    const double dcom = (last_new.com - last_old.com).norm();
    std::printf("{\"summary\": \"default (%s) against old (%s), best and median of %d\", "
                "\"trial_seconds\": %.3f, \"push_N\": %.1f, "
                "\"default_us_per_step\": %.1f, \"old_us_per_step\": %.1f, "
                "\"default_us_per_step_median\": %.1f, \"old_us_per_step_median\": %.1f, "
                "\"default_realtime_factor\": %.3f, \"old_realtime_factor\": %.3f, \"ratio\": %.3f, "
                "\"default_realtime_factor_cpu\": %.3f, \"old_realtime_factor_cpu\": %.3f, "
                "\"ratio_cpu\": %.3f, \"default_realtime_factor_median\": %.3f, "
                "\"old_realtime_factor_median\": %.3f, \"ratio_median\": %.3f, "
                "\"default_lcp_solves_per_step\": %.3f, \"old_lcp_solves_per_step\": %.3f, "
                "\"end_state_diff_pitch_rad\": %.3g, \"end_state_diff_com_m\": %.3g}\n",
                to_string(c.solver.stepper), to_string(old.solver.stepper), rounds, s,
                p.magnitude, 1e6 * best(wall_new) / steps, 1e6 * best(wall_old) / steps,
                1e6 * median(wall_new) / steps, 1e6 * median(wall_old) / steps, rt_new, rt_old,
                rt_new / rt_old, rtc_new, rtc_old, rtc_new / rtc_old, rtm_new, rtm_old,
                rtm_new / rtm_old, static_cast<double>(last_new.solves) / steps,
                static_cast<double>(last_old.solves) / steps, dpitch, dcom);
    // The same as a table, as make bench prints the planner's and the firmware's figures.
    std::printf("\nsimulation speed: %.3g s trial, %.0f N push, best (median) of %d runs each, "
                "one process\n", s, p.magnitude, rounds);
    std::printf("%-16s %20s %20s %14s %16s\n", "setting", "us a step", "x real time",
                "x real (CPU)", "LCP solves/step");
    auto row = [&](const char* name, const std::vector<double>& wall, const std::vector<double>& cpu,
                   const Result& r) {
        char us[32], rt[32];
        std::snprintf(us, sizeof us, "%.1f (%.1f)", 1e6 * best(wall) / steps,
                      1e6 * median(wall) / steps);
        std::snprintf(rt, sizeof rt, "%.2f (%.2f)", s / best(wall), s / median(wall));
        std::printf("%-16s %20s %20s %14.2f %16.3f\n", name, us, rt, s / best(cpu),
                    static_cast<double>(r.solves) / steps);
    };
    row((std::string("default (") + to_string(c.solver.stepper) + ")").c_str(), wall_new, cpu_new,
        last_new);
    row((std::string("old (") + to_string(old.solver.stepper) + ")").c_str(), wall_old, cpu_old,
        last_old);
    std::printf("default / old: %.2fx (median %.2fx, CPU %.2fx); end states differ by %.2g rad, "
                "%.2g m\n", rt_new / rt_old, rtm_new / rtm_old, rtc_new / rtc_old, dpitch, dcom);
    return 0;
}
