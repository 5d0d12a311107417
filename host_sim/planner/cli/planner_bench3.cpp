// planner_bench3.cpp - eq. 19 in 3-D against its reference: random problems
// (random_problem3.hpp), the default method timed in-process (steady_clock around solve3), the
// reference once; prints one JSON line per problem and a summary line.
#include <algorithm>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "wb/planner/random_problem3.hpp"
#include "wb/trial/cli.hpp"

using namespace wb::planner;

namespace {
constexpr const char* kProg = "planner-bench3";

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}
}  // namespace

int main(int argc, char** argv) {
    int count = 200, seed = 2013, repeat = 1;
    CLI::App app(
        "Solves COUNT random 3-D eq. 19 problems (alternating right and left arm) with the\n"
        "default method and the reference; prints one JSON line per problem (costs, status,\n"
        "time [us]) and a summary (optimal share: cost <= reference (1 + 1e-6) + 1e-7; p50,\n"
        "p99 of the default's time).\n",
        kProg);
    wb::trial::set_help(app, "usage: planner-bench3 [--count N] [--seed N] [--repeat N] [--grid-pitch N] "
                        "[--grid-roll N] [--polish-starts N] [--polish-evaluations N]",
                        "Exit status: 0 done, 2 usage error.");
    wb::trial::add_integer(app, "--count", &count, 1, 1000000, "problems");
    wb::trial::add_integer(app, "--seed", &seed, 0, 2147483647, "problem set seed");
    wb::trial::add_integer(app, "--repeat", &repeat, 1, 1000,
                           "timed default solves per problem (time_us: the fastest)");
    SolveOptions3 fast;
    wb::trial::add_integer(app, "--grid-pitch", &fast.grid_pitch, 2, 10000,
                           "default method: seed grid points over the shoulder pitch");
    wb::trial::add_integer(app, "--grid-roll", &fast.grid_roll, 2, 10000,
                           "default method: seed grid points over the shoulder roll");
    wb::trial::add_integer(app, "--polish-starts", &fast.polish_starts, 1, 1000,
                           "default method: grid minima polished");
    wb::trial::add_integer(app, "--polish-evaluations", &fast.polish_evaluations, 1, 100000,
                           "default method: SLSQP objective calls per polish");
    wb::trial::parse_or_exit(app, argc, argv);
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    SolveOptions3 reference;
    reference.method = Method::kReference;
    std::vector<double> times;
    int optimal = 0, compared = 0;
    for (int k = 0; k < count; ++k) {
        const Problem3 p = random_problem3(rng, k % 2 ? ArmSide::kLeft : ArmSide::kRight);
        Result3 d;
        double best_us = 1e300;
        for (int r = 0; r < repeat; ++r) {
            d = solve3(p, fast);
            best_us = std::min(best_us, d.solve_time_us);
        }
        const Result3 ref = solve3(p, reference);
        const bool both = d.status == Status::kOk && ref.status == Status::kOk;
        const bool is_optimal = both && d.cost <= ref.cost * (1 + 1e-6) + 1e-7;
        if (ref.status == Status::kOk) {
            ++compared;
            optimal += is_optimal;
            times.push_back(best_us);
        }
        nlohmann::json line = {{"id", k},
                               {"side", arm_side_name(p.arm.side)},
                               {"status", status_name(d.status)},
                               {"reference_status", status_name(ref.status)},
                               {"cost", d.cost},
                               {"reference_cost", ref.cost},
                               {"optimal", is_optimal},
                               {"time_us", best_us},
                               {"evaluations", d.evaluations},
                               {"reference_time_us", ref.solve_time_us}};
        std::cout << line.dump() << "\n";
    }
    nlohmann::json summary = {{"summary", true},
                              {"problems", count},
                              {"compared", compared},
                              {"optimal", optimal},
                              {"optimal_share", compared ? double(optimal) / compared : 0.0},
                              {"p50_us", percentile(times, 0.5)},
                              {"p99_us", percentile(times, 0.99)},
                              {"max_us", percentile(times, 1.0)}};
    std::cout << summary.dump() << std::endl;
    return 0;
}
