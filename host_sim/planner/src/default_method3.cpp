// default_method3.cpp - the fast 3-D method. The hand on the plane leaves two posture
// parameters per branch; the shoulder angles (q1, r) are one chart of them on each forearm-circle
// root, whose joint limits are a box. A coarse grid there finds the basins, SLSQP (polish3.hpp)
// refines the lowest, the stiffness half stays the exact box QP at every posture.
#include "methods3.hpp"

namespace wb::planner {

Best3 solve_default3(const Problem3& p, const StiffnessSolver3& s, const SolveOptions3& o) {
    int evaluations = 0;
    std::vector<PostureGrid3> grids;
    for (int root : {1, -1}) {
        grids.push_back(shoulder_grid3(p, s, root, o.grid_pitch, o.grid_roll, &evaluations));
    }
    grids.push_back(elbow_limit_grid3(p, s, o.grid_pitch, &evaluations));
    Best3 best = polish_grid_minima(p, s, grids, o.polish_starts, 1e-12, o.polish_evaluations);
    best.evaluations += evaluations;
    return best;
}

}  // namespace wb::planner
