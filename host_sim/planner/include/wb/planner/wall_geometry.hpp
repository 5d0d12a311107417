// wall_geometry.hpp - the hand-on-wall set of eq. 13 as a one-parameter family of postures.
//
// The wall x = mu z + rho is parametrised by arc length t along it, measured from the foot of
// the perpendicular from the shoulder: p(t) = d n + t tau, with n = (1, -mu)/sqrt(1 + mu^2) the
// unit normal, d = rho / sqrt(1 + mu^2) the shoulder-wall distance, tau = (mu, 1)/sqrt(1 + mu^2)
// pointing up along the wall. Each t has at most one posture per elbow branch (sign of q2), and
// the elbow limits bound |q2|, hence |p(t)|, hence |t|: that gives the t intervals below.
#pragma once

#include <vector>

#include "wb/planner/problem.hpp"

namespace wb::planner {

struct WallLine {
    Vec2 normal, tangent;
    double distance = 0;  // shoulder to the wall line [m]
    Vec2 point(double t) const { return distance * normal + t * tangent; }
};

WallLine wall_line(const Problem& p);

// A range of t on one elbow branch where the hand can be on the wall within the elbow limits.
struct WallInterval {
    int branch = 1;             // +1: q2 >= 0, -1: q2 <= 0
    double t_lo = 0, t_hi = 0;  // [m]
    double q2_abs_lo = 0, q2_abs_hi = 0;  // allowed |q2| on this branch [rad]
};

// Up to two intervals per branch (above and below the perpendicular foot), merged when they
// touch. Empty when the wall is out of reach.
std::vector<WallInterval> wall_intervals(const Problem& p, const WallLine& wall);

// Hand-on-wall posture at t on the interval's branch, computed without trigonometry (this is
// the inner loop of the default method): the elbow is the intersection of the circles
// |e| = l1 and |hand - e| = l2, on the clockwise side of the shoulder-hand line for branch +1.
// q2 is within the elbow limits by construction of the interval.
struct WallPose {
    Vec2 elbow, hand;
};
bool wall_pose(const Problem& p, const WallLine& wall, const WallInterval& in, double t,
               WallPose* out);

// The shoulder limits (eq. 15) as a test on the elbow direction (cross products, no atan2).
class ShoulderRange {
public:
    explicit ShoulderRange(const ArmModel& arm);
    bool contains(const Vec2& elbow) const;

private:
    Vec2 lo_, hi_;  // unit vectors at q1_min and q1_max
    bool wide_;     // range >= pi: test the excluded arc instead
};

// Eq. 15 (shoulder) and eq. 16 for a WallPose.
bool wall_pose_admissible(const Problem& p, const ShoulderRange& shoulder, const WallPose& pose);

// The angles of a WallPose: q1 wrapped into the shoulder range's representative, q2 clamped to
// the interval's |q2| range (this only removes rounding at the interval ends).
Vec2 wall_pose_angles(const Problem& p, const WallInterval& in, const WallPose& pose);

// Every t where a hand-on-wall posture meets a shoulder limit (eq. 15) or puts the elbow on the
// wall (eq. 16), on either branch: the only places where feasibility can change inside a wall
// interval. Closed form: at q1 = limit the elbow is fixed and the hand is a forearm-circle/wall
// intersection; with the elbow on the wall (|e| = l1) the hand is l2 further along the line.
std::vector<double> wall_critical_points(const Problem& p, const WallLine& wall);

// The other parametrisation: for a fixed shoulder angle q1 the elbow is fixed and the hand is
// where the forearm circle meets the wall line; root = +1 / -1 picks the intersection further
// up / down the wall. q2 is returned in (-pi, pi]. False when the circle misses the line.
bool wall_posture_for_shoulder(const Problem& p, const WallLine& wall, double q1, int root,
                               Vec2* q);


}  // namespace wb::planner
