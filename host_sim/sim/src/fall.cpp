// fall.cpp - latching fall detection.
#include "wb/sim/fall.hpp"

#include <cmath>

namespace wb::sim {

void FallDetector::update(double time, double pitch, double roll, double torso_pitch,
                          double torso_roll, double pelvis_height, const ContactForces& f) {
    if (s_.fallen) return;
    const int trunk = static_cast<int>(Part::Trunk);
    const char* why = nullptr;
    if (std::fabs(pitch) > c_.tilt_limit) why = "pelvis pitch above limit";
    else if (std::fabs(roll) > c_.tilt_limit) why = "pelvis roll above limit";
    else if (std::fabs(torso_pitch) > c_.tilt_limit) why = "torso pitch above limit";
    else if (std::fabs(torso_roll) > c_.tilt_limit) why = "torso roll above limit";
    else if (pelvis_height < c_.min_pelvis_height) why = "pelvis below height limit";
    else if (f.wall_points[trunk] > 0) why = "trunk touches the wall";
    else if (f.floor_points[trunk] > 0) why = "trunk touches the floor";
    if (why) s_ = {true, time, why};
}

}  // namespace wb::sim
