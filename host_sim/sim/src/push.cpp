// push.cpp - trapezoidal force pulses.
#include "wb/sim/push.hpp"

#include <algorithm>

namespace wb::sim {

bool push_active(const PushConfig& p, double t) {
    return t >= p.start && t < p.start + p.duration;
}

Eigen::Vector3d push_force(const PushConfig& p, double t) {
    if (!push_active(p, t)) return Eigen::Vector3d::Zero();
    Eigen::Vector3d d(p.direction[0], p.direction[1], p.direction[2]);
    if (d.norm() <= 0) return Eigen::Vector3d::Zero();
    d.normalize();
    double s = 1.0;
    const double r = std::min(p.ramp, 0.5 * p.duration);
    if (r > 0) {
        const double u = t - p.start, left = p.start + p.duration - t;
        s = std::min({1.0, u / r, left / r});
    }
    return p.magnitude * s * d;
}

}  // namespace wb::sim
