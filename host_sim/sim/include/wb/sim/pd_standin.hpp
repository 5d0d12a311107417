// pd_standin.hpp - an in-process stand-in for the four arm boards: a joint PD on the encoder
// counts, holding a posture. For tests and the benchmark only (the real law is the firmware's).
#pragma once

#include <array>

#include "wb/sim/sea.hpp"
#include "wb/sim/simulator.hpp"

namespace wb::sim {

class PdStandIn {
public:
    PdStandIn(const SeaConfig& c, double kp, double kd, double h) : c_(c), kp_(kp), kd_(kd), h_(h) {}

    // Targets = the link angles of the first sense() seen.
    void step(Simulator& sim) {
        const SimState s = sim.sense();
        for (int k = 0; k < kNumNodes; ++k) {
            const double q = counts_to_angle(s.node[k].link_counts, c_.link_counts_per_rev,
                                             c_.link_offset);
            const double th = counts_to_angle(s.node[k].motor_counts, c_.motor_counts_per_rev,
                                              c_.motor_offset);
            if (!init_) target_[k] = q, prev_[k] = th;
            const double w = (th - prev_[k]) / h_;  // motor encoder: 100x finer than the link's
            prev_[k] = th;
            sim.set_motor_torque(k + 1, kp_ * (target_[k] - q) - kd_ * w);
        }
        init_ = true;
    }

private:
    SeaConfig c_;
    double kp_, kd_, h_;
    bool init_ = false;
    std::array<double, kNumNodes> target_{}, prev_{};
};

}  // namespace wb::sim
