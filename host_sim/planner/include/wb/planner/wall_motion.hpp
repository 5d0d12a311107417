// wall_motion.hpp - the wall line of eq. 13 as the robot sees it from one shoulder while its
// body moves: x = mu z + rho in that shoulder's sagittal frame (the torso's axes), with the rates
// the planner needs to predict it at the moment a hand will arrive (the trunk keeps moving toward
// the wall between the trigger and the contact).
#pragma once

namespace wb::planner {

struct WallMotion {
    double rho = 0.30, mu = 0;       // now
    double rho_rate = 0, rho_accel = 0, mu_rate = 0;
    // |n_2|: the length of the wall plane's unit normal projected on the arm's plane (1 for a
    // wall square to it; sagittal_wall.hpp). A distance d to the line in the arm's plane is
    // d |n_2| to the plane: the hand sphere of radius r touches it r / |n_2| off the line.
    double normal_in_plane = 1;
    // The line expected `ahead` seconds from now: second order in rho, first order in mu.
    WallMotion predicted(double ahead) const {
        WallMotion w = *this;
        w.rho = rho + rho_rate * ahead + 0.5 * rho_accel * ahead * ahead;
        w.mu = mu + mu_rate * ahead;
        w.rho_rate = rho_rate + rho_accel * ahead;
        return w;
    }
};

}  // namespace wb::planner
