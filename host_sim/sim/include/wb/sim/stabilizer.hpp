// stabilizer.hpp - IMU-based lower-body stabilizer (position-controlled legs and waist).
//
// The paper (sec. III-A) only states what its stabilizer does: from the pelvis IMU and the joint
// angles it estimates the lower-body posture in the world and modifies it through inverse
// kinematics so as to (1) keep the CoM motion horizontal, (2) slow down the trunk's attitude
// changes, (3) low-pass filter high-frequency vibration; it does not prevent a fall. This one
// does exactly that, per leg in the sagittal plane with the foot assumed flat:
//   estimate: shank pitch  a_s = theta + q_hip + q_knee  (theta: filtered IMU pelvis pitch)
//   IK:       thigh pitch a_t with  l_t cos a_t + l_s cos a_s = z0   (hip height held: (1))
//             q_knee* = a_s - a_t,  q_hip* = a_t - theta_d,  theta_d = -(Kh theta + Dh theta')
//             (pelvis attitude target against the measured motion: (2))
//   ankle:    q_ank* = q_ank0 + Ka (a_s - a_s0) + Da a_s'   (ankle strategy, bounded)
//   lateral:  ankle and hip roll offsets Kl phi + Dl phi' (phi: pelvis roll), bounded; both 0
//             by default (a rate term pumps the foot-to-foot rocking: config.hpp)
//   waist:    q_w* = -(Kw theta + Dw theta'), bounded by waist_max_offset: the waist pitch
//             joint (URDF WaistLat) keeps the upper body erect (torso pitch = theta + q_w)
//   waist roll: q_r* = -(Kr phi + Dr phi') / a_x, bounded by waist_roll_max_offset: the waist
//             roll joint (URDF WaistSag, axis roll component a_x = 0.94) keeps the upper body
//             erect in roll (torso roll = phi + a_x q_r; its yaw component 0.34 q_r is left)
// Every offset from the nominal posture is bounded by max_offset (finite authority) and the
// setpoints pass a first-order low-pass at filter_hz (3). The restoring torque is the ankle
// servo's (the 395 Nm/rad leg springs), which the foot can only transmit while the centre of
// pressure is inside the sole: a large push tips the robot over the toes whatever the gains.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "wb/sim/config.hpp"
#include "wb/sim/urdf_model.hpp"

namespace wb::sim {

struct ImuReading {
    Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // pelvis in world
    Eigen::Vector3d gyro = Eigen::Vector3d::Zero();                // body frame [rad/s]
};

// Pitch (forward lean positive) and roll of a body from its rotation: the tilt of its z axis
// projected on the sagittal and frontal planes.
double body_pitch(const Eigen::Matrix3d& r);
double body_roll(const Eigen::Matrix3d& r);

class Stabilizer {
public:
    Stabilizer(const StabilizerConfig& c, const RobotModel& m, const PostureConfig& posture,
               double step);

    // The joints it drives (legs and waist) and their setpoints, refreshed by update().
    const std::vector<int>& joints() const { return joints_; }
    const std::vector<double>& setpoints() const { return setpoint_; }  // per joints()
    const std::vector<double>& nominal() const { return nominal_; }
    // Whether update() ever moves joint's setpoint off its nominal (waist and hip yaw: never;
    // waist roll: only with waist_roll_loop).
    bool adjusts(int joint) const;
    void update(const ImuReading& imu, const std::vector<double>& q,
                const std::vector<double>& qd);

private:
    struct Leg {
        int hip, knee, ankle, hip_roll, ankle_roll;  // joint indices
    };
    int slot(int joint) const;

    StabilizerConfig c_;
    double alpha_;       // low-pass coefficient per step
    double l_thigh_, l_shank_, z0_, a_s0_;
    std::vector<Leg> legs_;
    int waist_pitch_ = -1;  // WaistLat (the 2013 URDF's names are swapped: README)
    int waist_roll_ = -1;   // WaistSag
    double roll_per_rad_ = 1;  // torso roll per rad of WaistSag (its axis' x component)
    std::vector<int> joints_;
    std::vector<double> nominal_, setpoint_, filtered_;
    bool first_ = true;
};

}  // namespace wb::sim
