// arm2r.hpp - the arm of the planner: a 2R planar arm in its sagittal (XZ) plane.
//
// Frame: shoulder pitch axis at the origin, x forward (towards the wall), z up. Angles use the
// paper's convention (Fig. 4: q = [-0.67, 1.44] reaches a wall 0.30 m in front): q1 is the
// direction of the upper arm measured from +x towards +z, q2 is the forearm angle relative to the
// upper arm, same sense. The URDF angles (COMAN 2013, joints RShSag/RElbj and LShSag/LElbj, both
// about +y) are related to these by a constant affine map, see UrdfMapping and README.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>  // inverse() and determinant() of the 2x2 matrices

namespace wb::planner {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

// Link lengths [m] and joint limits [rad] (paper convention) of one arm.
struct ArmModel {
    double l1 = 0.1806;  // shoulder pitch axis to elbow axis (2013 URDF, in the XZ plane)
    double l2 = 0.2205;  // elbow axis to the wrist frame (2013 URDF)
    Vec2 q_min = Vec2::Zero();
    Vec2 q_max = Vec2::Zero();
};

// Affine map between the URDF joint angles a = [ShSag, Elbj] and the paper's q:
//   q1 = -pi/2 + delta1 - a1        (positive URDF pitch swings the arm backwards)
//   q2 = -(delta1 + delta2) - a2    (URDF elbow flexion is negative)
// delta1, delta2 are the small kinks of the 2013 URDF links: the elbow axis is 15 mm in front of
// the shoulder axis line and the wrist frame 15 mm behind the elbow axis line.
struct UrdfMapping {
    double delta1 = 0.0831412318884412;  // atan2(0.015, 0.180) [rad]
    double delta2 = 0.0680764582579995;  // atan2(0.015, 0.220) [rad]
};

Vec2 paper_from_urdf(const Vec2& a, const UrdfMapping& m = {});
Vec2 urdf_from_paper(const Vec2& q, const UrdfMapping& m = {});

// URDF joint ranges [a_min, a_max] mapped to the paper's convention (the map reverses order).
void paper_limits_from_urdf(const Vec2& a_min, const Vec2& a_max, const UrdfMapping& m,
                            Vec2* q_min, Vec2* q_max);

// COMAN 2013 arm: lengths above, limits RShSag -3.4034..1.6581, RElbj -2.3562..0 (URDF).
ArmModel coman_arm();

// Positions of the elbow and the hand (wrist frame) and the hand Jacobian dp/dq.
struct ArmPose {
    Vec2 elbow;
    Vec2 hand;
    Mat2 jacobian;  // columns j1 = perp(hand), j2 = perp(hand - elbow), perp(v) = (-v_z, v_x)
};

ArmPose forward_kinematics(const ArmModel& arm, const Vec2& q);

// Inverse kinematics of the hand position p on one elbow branch: branch = +1 gives q2 >= 0
// (the COMAN elbow-flexion side), branch = -1 gives q2 <= 0. q1 is returned in (-pi, pi].
// Returns false when |p| is outside [|l1 - l2|, l1 + l2].
bool inverse_kinematics(const ArmModel& arm, const Vec2& p, int branch, Vec2* q);

// q1 shifted by a multiple of 2*pi into [q_min1, q_min1 + 2*pi): the single representative
// that can satisfy the shoulder limits when their range is narrower than a full turn.
double wrap_to_range_start(double angle, double range_start);

}  // namespace wb::planner
