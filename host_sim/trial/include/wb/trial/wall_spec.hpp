// wall_spec.hpp - wb-sim's `--extra-wall SPEC`: a further wall (wb::sim::WallConfig) as
// comma-separated key=value pairs,
//   distance=0.35,yaw_deg=90[,incline=0][,friction=0.8]
// distance [m] > 0 and yaw_deg [deg] in [-180, 180] required, incline in [-1, 1] (default 0),
// friction in [0, 2] (default WallConfig's 0.8); numbers in the JSON grammar (cli.hpp). The
// geometry: config.hpp WallConfig, host_sim/sim/README.md "Walls".
#pragma once

#include <stdexcept>
#include <string>

#include "wb/sim/config.hpp"

namespace wb::trial {

// Throws WallSpecError naming the key (unknown, missing, given twice, not a number, out of
// range) or the malformed item.
struct WallSpecError : std::invalid_argument {
    using std::invalid_argument::invalid_argument;
};
wb::sim::WallConfig parse_wall_spec(const std::string& spec);

// Degrees to radians, exact for 0 (the primary wall's --wall-yaw 0 is the pre-yaw wall).
double yaw_from_degrees(double deg);

}  // namespace wb::trial
