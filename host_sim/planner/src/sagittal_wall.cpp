// sagittal_wall.cpp - see sagittal_wall.hpp.
#include "wb/planner/sagittal_wall.hpp"

#include <cmath>

namespace wb::planner {

bool sagittal_wall_line(const WallPlaneSpec& w, double shoulder_y, WallMotion* line) {
    const double c = std::cos(w.yaw), s = std::sin(w.yaw);
    // cos yaw at or below 1e-9: the wall is parallel to the arm's forward direction (to within
    // a nanoradian: cos(pi/2) rounds to 6e-17) or behind it; its line in the arm's plane is not
    // of the form x = mu' z + rho' ahead of the shoulder (an inclined side wall's is horizontal),
    // and the arm, which reaches forward, does not plan for it.
    if (!(c > 1e-9)) return false;
    WallMotion m;
    m.rho = (w.distance - shoulder_y * s) / c;
    m.mu = w.incline / c;
    m.normal_in_plane = std::sqrt((c * c + w.incline * w.incline) / (1 + w.incline * w.incline));
    *line = m;
    return true;
}

}  // namespace wb::planner
