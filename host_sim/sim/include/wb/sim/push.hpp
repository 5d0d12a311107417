// push.hpp - external push profiles (ScenarioConfig::pushes) evaluated at sim time.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "wb/sim/config.hpp"

namespace wb::sim {

// Force of push p at time t (world frame, N): trapezoid of the config (rectangle when ramp = 0).
Eigen::Vector3d push_force(const PushConfig& p, double t);

// True while push p acts at time t (start <= t < start + duration).
bool push_active(const PushConfig& p, double t);

}  // namespace wb::sim
