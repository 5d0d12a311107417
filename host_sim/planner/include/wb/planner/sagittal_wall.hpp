// sagittal_wall.hpp - the wall plane as one arm sees it: its line in the arm's sagittal plane.
//
// The wall is a plane (host_sim/sim README "Walls"): horizontal unit normal n_h = (cos yaw,
// sin yaw, 0) from the robot toward the wall (yaw about +z from +x, positive toward the robot's
// left), O the midpoint of the two shoulder pitch axes at the initial posture, and the points p
// with n_h . (p - O) = rho + mu (p_z - O_z): rho = distance [m], mu = incline. The planar arm of
// eq. 13 (shoulder pitch and elbow) moves in the vertical plane y = y_s through its shoulder; in
// that plane's frame (x forward, z up, origin on the shoulder pitch axis) the wall is the line
//   x = mu' z + rho',  rho' = (rho - y_s sin yaw) / cos yaw,  mu' = mu / cos yaw,
// the paper's eq. 13 again (yaw 0: rho' = rho, mu' = mu). A sphere of radius r touches the plane
// when its centre is r / |n_2| off the line along the line's normal, n_2 = (cos yaw, -mu) /
// sqrt(1 + mu^2) the plane's unit normal projected on the arm's plane (|n_2| = 1 at yaw 0).
#pragma once

#include "wb/planner/wall_motion.hpp"

namespace wb::planner {

struct WallPlaneSpec {
    double distance = 0.30;  // rho [m]
    double incline = 0.0;    // mu [-]
    double yaw = 0.0;        // [rad]
};

// The line of `w` in the sagittal plane of the shoulder at lateral offset shoulder_y from O [m].
// False when the wall does not face the arm's forward direction (cos yaw <= 0: a wall at the
// robot's side, whose line in that plane is not x = mu' z + rho' (horizontal when inclined, none
// when vertical), or behind it), which the planar arm reaching forward does not plan for; *line
// is then left unchanged.
bool sagittal_wall_line(const WallPlaneSpec& w, double shoulder_y, WallMotion* line);

}  // namespace wb::planner
