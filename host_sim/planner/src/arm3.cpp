// arm3.cpp - kinematics of the three-joint arm (URDF chain ShSag -> ShLat -> Elbj, yaw at 0).
#include "wb/planner/arm3.hpp"

#include <cmath>
#include <string>

namespace wb::planner {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Rotations about +y and +x (the URDF's joint axes), as Eigen writes them.
Mat3 rot_y(double a) {
    const double c = std::cos(a), s = std::sin(a);
    Mat3 r;
    r << c, 0, s, 0, 1, 0, -s, 0, c;
    return r;
}
Mat3 rot_x(double a) {
    const double c = std::cos(a), s = std::sin(a);
    Mat3 r;
    r << 1, 0, 0, 0, c, -s, 0, s, c;
    return r;
}
}  // namespace

const char* arm_side_name(ArmSide side) { return side == ArmSide::kRight ? "right" : "left"; }

bool arm_side_from_name(const std::string& name, ArmSide* side) {
    if (name == "right") return *side = ArmSide::kRight, true;
    if (name == "left") return *side = ArmSide::kLeft, true;
    return false;
}

UrdfMapping urdf_mapping(const Arm3Model& arm) {
    UrdfMapping m;
    m.delta1 = std::atan2(arm.upper.x(), -arm.upper.z());
    m.delta2 = std::atan2(-arm.fore.x(), -arm.fore.z());
    return m;
}

Vec3 arm3_from_urdf(const Arm3Model& arm, const Vec3& a) {
    const Vec2 q = paper_from_urdf(Vec2(a[0], a[2]), urdf_mapping(arm));
    return Vec3(q[0], a[1], q[1]);
}

Vec3 urdf_from_arm3(const Arm3Model& arm, const Vec3& q) {
    const Vec2 a = urdf_from_paper(Vec2(q[0], q[2]), urdf_mapping(arm));
    return Vec3(a[0], q[1], a[1]);
}

Arm3Model coman_arm3(ArmSide side) {
    Arm3Model arm;
    arm.side = side;
    Vec2 lo, hi;
    paper_limits_from_urdf(Vec2(-3.4034, -2.3562), Vec2(1.6581, 0.0), urdf_mapping(arm), &lo, &hi);
    const double roll_lo = side == ArmSide::kRight ? -2.094 : -0.31415;
    const double roll_hi = side == ArmSide::kRight ? 0.31415 : 2.094;
    arm.q_min = Vec3(lo[0], roll_lo, lo[1]);
    arm.q_max = Vec3(hi[0], roll_hi, hi[1]);
    return arm;
}

ArmModel planar_arm(const Arm3Model& arm) {
    ArmModel a;
    a.l1 = Vec2(arm.upper.x(), arm.upper.z()).norm();
    a.l2 = Vec2(arm.fore.x(), arm.fore.z()).norm();
    a.q_min = Vec2(arm.q_min[0], arm.q_min[2]);
    a.q_max = Vec2(arm.q_max[0], arm.q_max[2]);
    return a;
}

Arm3Pose forward_kinematics3(const Arm3Model& arm, const Vec3& q) {
    const Vec3 a = urdf_from_arm3(arm, q);
    const Mat3 pitch = rot_y(a[0]);
    const Mat3 shoulder = pitch * rot_x(a[1]);
    Arm3Pose pose;
    pose.elbow = shoulder * arm.upper;
    const Vec3 forearm = shoulder * (rot_y(a[2]) * arm.fore);
    pose.hand = pose.elbow + forearm;
    // Each column is axis x (hand - point on the axis), signed by dq/da: the paper's q1 and q2
    // run against the URDF's ShSag and Elbj (q = c - a), the roll is the URDF angle.
    const Vec3 y = Vec3::UnitY();
    pose.jacobian.col(0) = -y.cross(pose.hand);
    pose.jacobian.col(1) = (pitch * Vec3::UnitX()).cross(pose.hand);
    pose.jacobian.col(2) = -(shoulder * y).cross(forearm);
    return pose;
}

int inverse_kinematics3(const Arm3Model& arm, const Vec3& p, Vec3 out[4]) {
    const ArmModel planar = planar_arm(arm);
    const UrdfMapping m = urdf_mapping(arm);
    const double l1 = planar.l1, l2 = planar.l2;
    // |p| = |upper + R_y(a3) fore| fixes the elbow (the 2R law of cosines) up to its sign.
    const double c2 = (p.squaredNorm() - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    if (!(std::fabs(c2) <= 1 + 1e-12)) return 0;
    const double q2_abs = std::acos(std::fmin(1.0, std::fmax(-1.0, c2)));
    int n = 0;
    for (double sign : {1.0, -1.0}) {
        if (sign < 0 && q2_abs == 0) break;  // one straight-arm posture, not two
        const double q2 = sign * q2_abs;
        const double a3 = -(m.delta1 + m.delta2) - q2;
        const Vec3 v = arm.upper + rot_y(a3) * arm.fore;  // in the XZ plane (y = 0)
        // R_y(a1) R_x(r) v = p: the roll alone moves the hand off the XZ plane, p_y = -v_z sin r.
        const double s = -p.y() / v.z();
        if (!(std::fabs(s) <= 1 + 1e-12)) continue;
        const double r0 = std::asin(std::fmin(1.0, std::fmax(-1.0, s)));
        for (double r : {r0, kPi - r0}) {
            if (r != r0 && std::fabs(std::cos(r0)) < 1e-15) break;  // the two rolls coincide
            // The rolled v, (v_x, v_z cos r) in XZ, is turned by the pitch onto (p_x, p_z):
            // R_y(a1) turns the XZ plane clockwise by a1.
            const double a1 = std::atan2(v.z() * std::cos(r), v.x()) - std::atan2(p.z(), p.x());
            const Vec2 q = paper_from_urdf(Vec2(a1, a3), m);
            out[n++] = Vec3(std::remainder(q[0], 2 * kPi), std::remainder(r, 2 * kPi), q2);
        }
    }
    return n;
}

}  // namespace wb::planner
