// arm2r.cpp - kinematics of the 2R sagittal arm and the paper <-> URDF angle map.
#include "wb/planner/arm2r.hpp"

#include <cmath>

namespace wb::planner {

namespace {
constexpr double kPi = 3.14159265358979323846;

Vec2 perp(const Vec2& v) { return Vec2(-v.y(), v.x()); }
}  // namespace

Vec2 paper_from_urdf(const Vec2& a, const UrdfMapping& m) {
    return Vec2(-kPi / 2 + m.delta1 - a.x(), -(m.delta1 + m.delta2) - a.y());
}

Vec2 urdf_from_paper(const Vec2& q, const UrdfMapping& m) {
    // The map is an involution up to its constant: a = c - q with the same c as q = c - a.
    return Vec2(-kPi / 2 + m.delta1 - q.x(), -(m.delta1 + m.delta2) - q.y());
}

void paper_limits_from_urdf(const Vec2& a_min, const Vec2& a_max, const UrdfMapping& m,
                            Vec2* q_min, Vec2* q_max) {
    // q = c - a is decreasing in a, so the URDF upper limit becomes the paper's lower limit.
    *q_min = paper_from_urdf(a_max, m);
    *q_max = paper_from_urdf(a_min, m);
}

ArmModel coman_arm() {
    ArmModel arm;
    paper_limits_from_urdf(Vec2(-3.4034, -2.3562), Vec2(1.6581, 0.0), UrdfMapping{}, &arm.q_min,
                           &arm.q_max);
    return arm;
}

ArmPose forward_kinematics(const ArmModel& arm, const Vec2& q) {
    const double s1 = std::sin(q.x()), c1 = std::cos(q.x());
    const double s12 = std::sin(q.x() + q.y()), c12 = std::cos(q.x() + q.y());
    ArmPose pose;
    pose.elbow = Vec2(arm.l1 * c1, arm.l1 * s1);
    const Vec2 forearm(arm.l2 * c12, arm.l2 * s12);
    pose.hand = pose.elbow + forearm;
    // dp/dq1 rotates the whole arm about the shoulder, dp/dq2 only the forearm about the elbow.
    pose.jacobian.col(0) = perp(pose.hand);
    pose.jacobian.col(1) = perp(forearm);
    return pose;
}

bool inverse_kinematics(const ArmModel& arm, const Vec2& p, int branch, Vec2* q) {
    const double l1 = arm.l1, l2 = arm.l2;
    const double c2 = (p.squaredNorm() - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    // A tolerance of a few ulps keeps the fully stretched arm (|p| = l1 + l2) reachable.
    if (!(std::fabs(c2) <= 1 + 1e-12)) return false;
    const double q2 = (branch >= 0 ? 1.0 : -1.0) * std::acos(std::fmin(1.0, std::fmax(-1.0, c2)));
    const double q1 =
        std::atan2(p.y(), p.x()) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
    *q = Vec2(std::remainder(q1, 2 * kPi), q2);
    return true;
}

double wrap_to_range_start(double angle, double range_start) {
    double d = std::fmod(angle - range_start, 2 * kPi);
    if (d < 0) d += 2 * kPi;
    return range_start + d;
}

}  // namespace wb::planner
