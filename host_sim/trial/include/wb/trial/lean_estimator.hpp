// lean_estimator.hpp - what the robot knows of its own motion, estimated as on board: from the
// pelvis IMU attitude and the joint encoders (legs, waist, arms), the URDF model (kinematics,
// masses) and the known wall, never from the simulation's ground truth.
//
// Leg odometry with a contact assumption: forward kinematics from the pelvis, turned into a
// world-aligned frame by the IMU attitude, gives every link relative to the pelvis. The soles
// stay where they were at the start (no slip): each sole's lowest corners (within 2 mm of its
// lowest: the whole sole when flat, the toe or heel edge when it tips) are taken to be at their
// start positions, which places the pelvis, hence the CoM and the shoulders, in the world frame
// of the start (origin at the pelvis's start position, axes of the world). Velocities and
// accelerations are backward differences through first-order low-passes.
//
// What it gives the planner:
//   - the lean of eq. 1: theta = atan(x / h), x the horizontal travel toward the wall (along the
//     wall's horizontal normal n_h, in the floor plane) of the capture point
//     xi = x_com + x_com' / omega0 (omega0 = sqrt(g / z_com), the linear inverted pendulum of the
//     paper's Sec. II) from its start value, or of the CoM alone (LeanSource), h the constant CoM
//     height of eq. 1; for a wall square to +x this is the forward travel, for a wall at the
//     robot's side the lateral one;
//   - per arm, the wall line x = mu z + rho in that shoulder's sagittal frame (the torso's axes:
//     the frame of eq. 13), now and its rates, to predict it at the moment the hand will arrive.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "wb/planner/wall_motion.hpp"
#include "wb/sim/urdf_model.hpp"

namespace wallbrace {
class robot_state_t;
}

namespace wb::trial {

enum class LeanSource { kCapturePoint, kCom, kShoulderCapture };
const char* lean_source_name(LeanSource s);
bool lean_source_from_name(const std::string& name, LeanSource* s);

struct LeanEstimatorConfig {
    std::string model_path;          // URDF (empty: the packaged 2013 model)
    double wall_distance = 0.30;     // L: wall line x = mu z + rho in the start shoulder frame
    double wall_mu = 0.0;
    // The wall's yaw [rad]: the plane of host_sim/planner sagittal_wall.hpp (L along its
    // horizontal normal from the midpoint of the shoulder axes; 0: square to +x, eq. 13).
    double wall_yaw = 0.0;
    double com_height = 0.39;        // h of eq. 1 (paper), only for theta = atan(x / h)
    LeanSource source = LeanSource::kCapturePoint;
    double gravity = 9.81;
    // Sole geometry in each sole frame (the robot's foot: toe +0.13, heel -0.07 from the ankle,
    // 0.10 m wide; models/coman/README.md and the simulation's foot shapes).
    double toe = 0.13, heel = -0.07, half_width = 0.05;
    double contact_band = 0.002;     // [m] corners this close to the sole's lowest are on the floor
    // The trunk's front (the chest) ahead of the shoulder axes: the chest box of the simulated
    // COMAN, 0.14 m deep around 0.055 m ahead of the torso frame, whose shoulder axes are at
    // -0.015 m (host_sim/sim robot_shapes.cpp, the URDF's RShSag origin) [m]
    double trunk_front = 0.07;
    double velocity_hz = 30.0;       // low-pass of the velocities (design: 500 Hz samples)
    double acceleration_hz = 15.0;   // low-pass of the accelerations (design)
};

struct LeanEstimate {
    bool valid = false;
    double t = 0;
    Eigen::Vector3d com = Eigen::Vector3d::Zero(), com_velocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();  // midpoint of the shoulder axes
    Eigen::Vector3d shoulder_velocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d shoulder_acceleration = Eigen::Vector3d::Zero();  // the arms' base
    double omega0 = 0;               // sqrt(g / z_com) [1/s]
    double capture_point = 0;        // xi along the wall's normal n_h (world x for yaw 0) [m]
    double travel = 0;               // x of eq. 1: xi (or x_com) minus its start value, along
                                     // n_h [m]
    double theta = 0;                // atan(travel / h) [rad]
    double torso_pitch = 0;          // from the IMU and the waist encoder [rad]
    std::array<planner::WallMotion, 2> wall;  // per arm: 0 right, 1 left
    // How the robot would land on the wall now (host_sim/planner impact.hpp): the shoulders'
    // speed toward the wall and height above the floor, the trunk's clearance to the wall at
    // the shoulders, the body's inertia about the soles' front edge, each hand's height.
    double approach_speed = 0, shoulder_height = 0, clearance = 0, pivot_inertia = 0;
    std::array<double, 2> hand_height{};
};

class LeanEstimator {
public:
    explicit LeanEstimator(const LeanEstimatorConfig& c);
    const LeanEstimate& update(const wallbrace::robot_state_t& s);
    const LeanEstimate& estimate() const { return e_; }
    const LeanEstimatorConfig& config() const { return c_; }
    const sim::RobotModel& model() const { return model_; }
    // The last update's link-frame poses of every body in the world-aligned frame of the pelvis
    // (the IMU attitude; origin at the pelvis), and the torso's rotation in it.
    const std::vector<Eigen::Isometry3d>& link_poses() const { return fk_; }
    const Eigen::Matrix3d& torso_rotation() const { return torso_rot_; }

private:
    struct Sole {
        int body = -1;
        Eigen::Isometry3d pose;                 // sole frame in its body's link frame
        std::array<Eigen::Vector3d, 4> start;   // corners in the world frame of the start
    };
    std::vector<double> joint_angles(const wallbrace::robot_state_t& s) const;

    LeanEstimatorConfig c_;
    sim::RobotModel model_;
    std::vector<int> joint_of_message_;  // message joint index -> model joint (-1: unknown)
    std::array<Sole, 2> soles_;
    std::array<int, 2> shoulder_joint_{};
    std::array<int, 2> arm_plane_joint_{};  // RShLat, LShLat: each arm's sagittal plane
    std::array<sim::Frame, 2> wrist_;  // the hands (r_wrist, l_wrist)
    int torso_ = -1;
    Eigen::Vector3d wall_n_ = Eigen::Vector3d::Zero();
    Eigen::Vector3d wall_h_ = Eigen::Vector3d::UnitX();  // n_h: horizontal, toward the wall
    double wall_d_ = 0;
    double travel0_ = 0;
    LeanEstimate e_;
    std::vector<Eigen::Isometry3d> fk_;
    Eigen::Matrix3d torso_rot_ = Eigen::Matrix3d::Identity();
    // filter state
    bool primed_ = false;
    Eigen::Vector3d com_prev_ = Eigen::Vector3d::Zero(), shoulder_prev_ = Eigen::Vector3d::Zero();
    std::array<double, 2> rho_prev_{}, rho_rate_prev_{}, mu_prev_{};
    std::vector<std::string> names_cache_;
};

}  // namespace wb::trial
