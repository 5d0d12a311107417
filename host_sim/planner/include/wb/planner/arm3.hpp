// arm3.hpp - the planner's three-joint arm: shoulder pitch, shoulder roll, elbow (yaw held at 0).
//
// Frame (the 2-D planner's shoulder frame extended, README "Eq. 19 in 3-D"): x forward, y left,
// z up, the origin where the shoulder pitch axis meets the shoulder roll axis. In the 2013 URDF
// that point is 0.0733 m outboard of the ShSag joint origin along the pitch axis (RShLat origin
// (0, -0.0733, 0) in RShp, LShLat (0, +0.0733, 0)); the pitch axis (+y) passes through it, so a
// pitch rotation leaves it fixed and the shoulder is a spherical two-axis joint about it.
//
// Angles q = [q1, r, q2]:
//   q1  shoulder pitch in the paper's convention (arm2r.hpp: direction of the upper arm from +x
//       towards +z, seen with the roll at 0),
//   r   shoulder roll, the URDF angle itself (RShLat / LShLat about +x of the rolled frame),
//   q2  elbow in the paper's convention (forearm relative to the upper arm).
// Pitch and elbow map to the URDF by arm2r.hpp's UrdfMapping, whose kinks follow from the link
// vectors below. Joint order everywhere (q, k_qi, k_qf): pitch, roll, elbow.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products of the Jacobian columns
#include <string>

#include "wb/planner/arm2r.hpp"

namespace wb::planner {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

enum class ArmSide { kRight, kLeft };
const char* arm_side_name(ArmSide side);
bool arm_side_from_name(const std::string& name, ArmSide* side);

struct Arm3Model {
    ArmSide side = ArmSide::kRight;
    // Shoulder centre to the elbow axis at zero angles: RShLat -> RShYaw (0, 0, -0.04480847) plus
    // RShYaw -> RElbj (0.015, 0, -0.13519153) of the 2013 URDF [m].
    Vec3 upper = Vec3(0.015, 0.0, -0.18);
    // Elbow axis to the wrist frame: r_wrist_joint (-0.015, 0, -0.22) in RElb [m].
    Vec3 fore = Vec3(-0.015, 0.0, -0.22);
    Vec3 q_min = Vec3::Zero();  // [q1, r, q2] lower limits [rad]
    Vec3 q_max = Vec3::Zero();
};

// The kinks of the URDF links as arm2r.hpp's UrdfMapping: delta1 = atan2(upper_x, -upper_z),
// delta2 = atan2(-fore_x, -fore_z).
UrdfMapping urdf_mapping(const Arm3Model& arm);
// [ShSag, ShLat, Elbj] (URDF) <-> [q1, r, q2] (this file's convention).
Vec3 arm3_from_urdf(const Arm3Model& arm, const Vec3& a);
Vec3 urdf_from_arm3(const Arm3Model& arm, const Vec3& q);

// COMAN 2013: ShSag -3.4034..1.6581, Elbj -2.3562..0 (both arms); RShLat -2.094..0.31415,
// LShLat -0.31415..2.094 (URDF limits). The left arm is the right one mirrored in the sagittal
// plane y -> -y: a rotation about +y is unchanged by the mirror and one about +x changes sign, so
// the left roll range is the right one negated (which is what the URDF lists), and with the
// origin on the roll axis the link vectors (y = 0) are the same for both arms.
Arm3Model coman_arm3(ArmSide side);

// Straight-line link lengths |upper|, |fore| (the 2-D model's l1, l2 without arm2r's 0.1 mm
// rounding).
ArmModel planar_arm(const Arm3Model& arm);

struct Arm3Pose {
    Vec3 elbow;     // on the elbow axis [m]
    Vec3 hand;      // the wrist frame [m]
    Mat3 jacobian;  // dhand/dq, columns for q1, r, q2
};

Arm3Pose forward_kinematics3(const Arm3Model& arm, const Vec3& q);

// Every posture (at most 4: two elbow branches x two pitch solutions) that puts the hand at p,
// with r and q1 wrapped to (-pi, pi] and q2 in [-pi, pi]; joint limits not applied. Empty when
// |p| is outside the elbow's reach or p lies where the roll cannot bring it.
int inverse_kinematics3(const Arm3Model& arm, const Vec3& p, Vec3 out[4]);

}  // namespace wb::planner
