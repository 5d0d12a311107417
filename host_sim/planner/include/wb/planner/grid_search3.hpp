// grid_search3.hpp - seeds for the 3-D posture search: a grid of hand-on-wall postures, its
// local minima, and their SLSQP polish (polish3.hpp), shared by the default and the reference.
#pragma once

#include <vector>

#include "wb/planner/polish3.hpp"

namespace wb::planner {

// One grid point: an admissible hand-on-wall posture and its V, or none (infinite value).
struct GridPoint3 {
    Vec3 q = Vec3::Zero();
    double cost_sq;
};

// A rows x cols grid (row-major) of one branch of a posture parametrisation.
struct PostureGrid3 {
    int rows = 0, cols = 0;
    std::vector<GridPoint3> points;
};

// Indices of the grid's local minima (no 8-neighbour strictly lower), lowest first.
std::vector<int> grid_local_minima(const PostureGrid3& grid);

// The (q1, r) grid on one forearm-circle root: q1 and r uniform over their ranges (a pinned
// range gives one column).
PostureGrid3 shoulder_grid3(const Problem3& p, const StiffnessSolver3& s, int root, int n_pitch,
                            int n_roll, int* evaluations);

// The postures with the elbow at one of its limits (eq. 15 active there, where a thin feasible
// sliver can fall between the (q1, r) grid's points, as the 2-D planner's critical points say):
// the hand on the circle where the plane meets the sphere |p| = reach(q2 limit), n points on
// it, every IK branch with that q2; one row per limit.
PostureGrid3 elbow_limit_grid3(const Problem3& p, const StiffnessSolver3& s, int n,
                               int* evaluations);

struct Best3 {
    Vec3 q = Vec3::Zero();
    double cost_sq;
    int evaluations = 0;
    bool found() const;
};

// Polishes the `starts` lowest local minima of the grids and returns the best polished point.
Best3 polish_grid_minima(const Problem3& p, const StiffnessSolver3& s,
                         const std::vector<PostureGrid3>& grids, int starts, double xtol_rel,
                         int max_evaluations);

}  // namespace wb::planner
