// fall.hpp - the documented fall criterion of a trial.
//
// A trial has fallen at the first step where any of:
//   - pelvis (IMU) pitch or roll magnitude above tilt_limit (0.7 rad: twice the paper's
//     trigger threshold theta_th = 0.3672 rad, past any recoverable lean on the feet);
//   - torso (chest) pitch or roll magnitude above tilt_limit: the upper body folded over at the
//     waist, forward or sideways (a stabilizer that keeps the pelvis level but lets the trunk
//     collapse has not kept the robot up);
//   - pelvis link origin (hip pitch axes) below min_pelvis_height (nominal 0.47 m);
//   - the trunk (pelvis or chest shapes) touching the wall or the floor: without arms, that is
//     the robot lying on the obstacle. Every wall counts (ContactForces::wall_points sums the
//     trunk's points on any wall plane), so a trunk against a side wall is judged as against
//     the front wall.
// It latches: the reason and time of the first detection are kept.
#pragma once

#include <string>

#include "wb/sim/contact.hpp"

namespace wb::sim {

struct FallCriterion {
    double tilt_limit = 0.7;          // [rad]
    double min_pelvis_height = 0.30;  // [m]
};

struct FallStatus {
    bool fallen = false;
    double time = 0;
    std::string reason;
};

class FallDetector {
public:
    explicit FallDetector(FallCriterion c = {}) : c_(c) {}
    void update(double time, double pitch, double roll, double torso_pitch, double torso_roll,
                double pelvis_height, const ContactForces& f);
    const FallStatus& status() const { return s_; }

private:
    FallCriterion c_;
    FallStatus s_;
};

}  // namespace wb::sim
