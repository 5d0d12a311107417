// pso.hpp - a small, seeded, deterministic particle swarm (global-best topology).
//
// Used by the paper method for its initial guess ("a Particle Swarm Optimization step to move
// towards a configuration that can be used as good initial guess", Sec. III-B). Constants are
// Clerc & Kennedy's constriction values (w = 0.7298, c1 = c2 = 1.49618); positions are clamped
// to the box with the offending velocity component zeroed. The random numbers come from
// SplitMix64, so a seed gives the same swarm on every platform (std:: distributions are
// implementation-defined).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace wb::planner {

struct PsoOptions {
    int particles = 24;
    int iterations = 40;
    std::uint64_t seed = 1;
    double inertia = 0.7298;
    double c_personal = 1.49618;
    double c_global = 1.49618;
};

struct PsoResult {
    std::vector<double> x;
    double f = 0;
    int evaluations = 0;
    int iterations = 0;
};

// Minimises f over the box [lo, hi] (same sizes).
PsoResult particle_swarm(const std::function<double(const std::vector<double>&)>& f,
                         const std::vector<double>& lo, const std::vector<double>& hi,
                         const PsoOptions& o);

// SplitMix64 (Steele, Lea, Flood 2014): a tiny, well-mixed generator; uniform in [0, 1).
class SplitMix64 {
public:
    explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next();
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

private:
    std::uint64_t state_;
};

}  // namespace wb::planner
