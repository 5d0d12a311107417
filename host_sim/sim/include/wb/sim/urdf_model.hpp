// urdf_model.hpp - the rigid-body tree of a URDF, parsed with urdfdom, in plain Eigen types.
//
// Massless links hung on fixed joints (sole, wrist, torso frames...) are not bodies: they become
// named frames on their nearest massive ancestor. Only revolute joints are kept as joints.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace wb::sim {

struct Body {
    std::string name;
    int parent_joint = -1;         // index into RobotModel::joints, -1 for the root
    double mass = 0;               // [kg]
    Eigen::Vector3d com{0, 0, 0};  // centre of mass in the link frame [m]
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, link-frame axes
};

struct Joint {
    std::string name;
    int parent = -1, child = -1;   // body indices
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame in parent at q=0
    Eigen::Vector3d axis{0, 0, 1}; // unit, in the joint (= child) frame
    double lower = 0, upper = 0;   // [rad]
    double effort = 0, velocity = 0, damping = 0;
};

struct Frame {
    std::string name;
    int body = -1;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // in the body's link frame
};

class RobotModel {
public:
    static RobotModel load(const std::string& urdf_path);  // throws std::runtime_error

    const std::vector<Body>& bodies() const { return bodies_; }
    const std::vector<Joint>& joints() const { return joints_; }
    const std::vector<Frame>& frames() const { return frames_; }
    int body_index(const std::string& name) const;   // -1 when absent
    int joint_index(const std::string& name) const;
    const Frame& frame(const std::string& name) const;  // throws when absent
    double total_mass() const;

    // Link-frame poses of every body for joint angles q (size joints()), root at `root`.
    // Bodies are ordered parents first, so one forward pass suffices.
    std::vector<Eigen::Isometry3d> forward_kinematics(
        const std::vector<double>& q, const Eigen::Isometry3d& root) const;

private:
    std::vector<Body> bodies_;
    std::vector<Joint> joints_;
    std::vector<Frame> frames_;
};

}  // namespace wb::sim
