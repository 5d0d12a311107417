// pso.cpp - deterministic global-best particle swarm over a box.
#include "wb/planner/pso.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>

namespace wb::planner {

std::uint64_t SplitMix64::next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

PsoResult particle_swarm(const std::function<double(const std::vector<double>&)>& f,
                         const std::vector<double>& lo, const std::vector<double>& hi,
                         const PsoOptions& o) {
    const std::size_t dim = lo.size();
    const int n = std::max(1, o.particles);
    SplitMix64 rng(o.seed);
    std::vector<std::vector<double>> x(n, std::vector<double>(dim)), v = x, best_x = x;
    std::vector<double> best_f(n, std::numeric_limits<double>::infinity());
    PsoResult out;
    out.f = std::numeric_limits<double>::infinity();
    out.x = lo;
    for (int i = 0; i < n; ++i) {
        for (std::size_t d = 0; d < dim; ++d) {
            const double range = hi[d] - lo[d];
            x[i][d] = lo[d] + rng.uniform() * range;
            v[i][d] = (rng.uniform() - 0.5) * 0.2 * range;  // |v0| <= 10 % of the range
        }
    }
    for (int it = 0; it <= o.iterations; ++it) {
        for (int i = 0; i < n; ++i) {
            const double fi = f(x[i]);
            ++out.evaluations;
            if (fi < best_f[i]) best_f[i] = fi, best_x[i] = x[i];
            if (fi < out.f) out.f = fi, out.x = x[i];
        }
        if (it == o.iterations) break;
        out.iterations = it + 1;
        for (int i = 0; i < n; ++i) {
            for (std::size_t d = 0; d < dim; ++d) {
                const double r1 = rng.uniform(), r2 = rng.uniform();
                v[i][d] = o.inertia * v[i][d] + o.c_personal * r1 * (best_x[i][d] - x[i][d]) +
                          o.c_global * r2 * (out.x[d] - x[i][d]);
                x[i][d] += v[i][d];
                if (x[i][d] < lo[d]) x[i][d] = lo[d], v[i][d] = 0;
                if (x[i][d] > hi[d]) x[i][d] = hi[d], v[i][d] = 0;
            }
        }
    }
    return out;
}

}  // namespace wb::planner
