// hand_force.hpp - the force of the wall on each hand as the robot can know it: from the spring
// torques its arm joint boards measure (TELEM_A tau_s = k_qf (th_m - q), the series spring of
// each SEA, firmware/core README), less the arm's own weight by the URDF model, through the
// arm's statics. No force sensor: the SEA springs are COMAN's joint-torque sensors.
//
// Per arm, the subtree of each joint (shoulder pitch: the whole arm; elbow: the forearm) turns
// about the joint axis a_j at its origin o_j as
//   tau_s,j + a_j . sum_b (c_b - o_j) x (m_b (g - a_0)) + a_j . ((p_h - o_j) x f) - b_j q'_j
//     = sum_k M_jk q''_k
// where p_h is the point of the hand sphere that touches the wall (its centre, the wrist frame,
// plus its radius along the wall's normal: the friction on the wall acts there, 3 cm from the
// wrist, and its moment is not small: 0.5 Nm for 16 N of friction), and M the arm's
// joint-space inertia from the URDF (the Coriolis terms vanish with the
// forearm's centre of mass on the elbow axis, as in the 2013 model, and are neglected),
// with c_b, m_b the bodies' centres of mass and masses, b_j the
// URDF joint damping, and f = f_x x_s + f_z z_s in the arm's sagittal plane (the torso's x and z
// axes: the shoulder frame of the planner). Two joints, two unknowns: f = A^-1 r.
// q'' from successive telemetry rates (TELEM_A q_dot, 150 Hz low-pass on the board, every
// 5 ms), and a_0 the acceleration of the shoulders the arm hangs on (the estimator's odometry: a
// push accelerates the trunk by 1-3 m/s^2, which would read as 3-9 N on the 3 kg arm). In an
// impact the accelerations change faster than the 5 ms telemetry resolves (measured: errors of
// 100 N for 20 ms when the hand strikes the wall mid-swing), so the estimate is given with the
// inertial torque it corrected for (HandForce::inertial_torque), and the contact rules use it
// only where that is small (host_sim/planner contact_alpha.hpp).
// With the elbow near straight the two rows are nearly parallel and the force along the arm is
// not observable: the estimate is then not given (valid false).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "wb/sim/urdf_model.hpp"

namespace wb::trial {

struct HandForce {
    bool valid = false;
    Eigen::Vector2d f = Eigen::Vector2d::Zero();  // on the hand, shoulder frame (x, z) [N]
    // the torque of the arm's weight about [shoulder pitch, elbow], URDF sign (known always) [Nm]
    Eigen::Vector2d gravity_torque = Eigen::Vector2d::Zero();
    // M q'': the arm's inertial torque the estimate corrected for [Nm]
    Eigen::Vector2d inertial_torque = Eigen::Vector2d::Zero();
};

class HandForceEstimator {
public:
    // The model's arm joints and wrist frames by their URDF names (RShSag, RElbj, r_wrist and
    // the left ones); throws std::runtime_error when the model lacks one.
    explicit HandForceEstimator(const sim::RobotModel& model, double gravity = 9.81);
    // link: every body's link-frame pose in a world-aligned frame (LeanEstimator::link_poses);
    // torso: the torso's rotation in it; tau_s, qd, sample_t: spring torque [Nm], link rate
    // [rad/s] and the sim time of their telemetry (< 0: none yet) of nodes 1..4 (right shoulder,
    // right elbow, left shoulder, left elbow); base_accel: the shoulders' acceleration in that
    // frame [m/s^2]; contact_offset: per arm, the touching point of the hand sphere from its
    // centre in the sagittal frame (x, z), its radius along the wall's normal [m].
    std::array<HandForce, 2> estimate(const std::vector<Eigen::Isometry3d>& link,
                                      const Eigen::Matrix3d& torso,
                                      const std::array<double, 4>& tau_s,
                                      const std::array<double, 4>& qd,
                                      const std::array<double, 4>& sample_t,
                                      const Eigen::Vector3d& base_accel,
                                      const std::array<Eigen::Vector2d, 2>& contact_offset);

    // Smallest ratio of A's singular values for which the estimate is given.
    static constexpr double kMinConditionRatio = 0.05;
    // The largest inertial torque |M q''| [Nm] at which the estimate is taken as quasi-static
    // (a hand on the wall or at rest): 0.5 Nm is 1.7 N at the hand 0.3 m from the shoulder.
    static constexpr double kQuasiStaticTorque = 0.5;
    // Low-pass of the joint accelerations taken from successive telemetry rates [Hz].
    static constexpr double kAccelHz = 40.0;

private:
    struct Arm {
        std::array<int, 2> joint{};                // shoulder pitch, elbow (model joints)
        std::array<std::vector<int>, 2> subtree;   // bodies moved by each joint
        int wrist_body = -1;
        Eigen::Vector3d wrist_in_body = Eigen::Vector3d::Zero();
    };
    const sim::RobotModel& model_;
    double g_;
    std::array<Arm, 2> arms_;
    // per node: the last telemetry time and rate seen, and the acceleration between the last two
    std::array<double, 4> last_t_{{-1, -1, -1, -1}}, last_qd_{}, qdd_{};
};

}  // namespace wb::trial
