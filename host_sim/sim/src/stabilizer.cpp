// stabilizer.cpp - see stabilizer.hpp for the law.
#include "wb/sim/stabilizer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wb::sim {

double body_pitch(const Eigen::Matrix3d& r) { return std::atan2(r(0, 2), r(2, 2)); }
double body_roll(const Eigen::Matrix3d& r) { return std::atan2(-r(1, 2), r(2, 2)); }

namespace {

int need(const RobotModel& m, const char* name) {
    const int j = m.joint_index(name);
    if (j < 0) throw std::runtime_error(std::string("stabilizer: no joint ") + name);
    return j;
}

// Sagittal distance between the axes of joints a (proximal) and b (distal) of one chain.
double segment(const RobotModel& m, int a, int b) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int j = b; j != a;) {
        d += m.joints()[j].origin.translation();  // all joint frames are parallel at q = 0
        j = m.bodies()[m.joints()[j].parent].parent_joint;
        if (j < 0) throw std::runtime_error("stabilizer: joints not on one chain");
    }
    return std::hypot(d.x(), d.z());
}

}  // namespace

Stabilizer::Stabilizer(const StabilizerConfig& c, const RobotModel& m,
                       const PostureConfig& p, double step)
    : c_(c) {
    const double tau = 1.0 / (2 * M_PI * c.filter_hz);
    alpha_ = step / (step + tau);
    for (const char* side : {"R", "L"}) {
        const std::string s(side);
        Leg g{need(m, (s + "HipSag").c_str()), need(m, (s + "KneeSag").c_str()),
              need(m, (s + "AnkSag").c_str()), need(m, (s + "HipLat").c_str()),
              need(m, (s + "AnkLat").c_str())};
        legs_.push_back(g);
        for (const char* j : {"HipSag", "HipLat", "HipYaw", "KneeSag", "AnkLat", "AnkSag"}) {
            joints_.push_back(need(m, (s + j).c_str()));
            const std::string n(j);
            nominal_.push_back(n == "HipSag" ? p.hip_pitch
                               : n == "KneeSag" ? p.knee
                               : n == "AnkSag" ? p.ankle_pitch
                                               : 0.0);
        }
    }
    for (const char* j : {"WaistSag", "WaistLat", "WaistYaw"}) {
        joints_.push_back(need(m, j));
        nominal_.push_back(0.0);
    }
    waist_pitch_ = need(m, "WaistLat");
    waist_roll_ = need(m, "WaistSag");
    // The roll the joint gives the torso per rad: its axis' x component in the pelvis frame
    // (0.94 on the 2013 URDF; the joint frame is parallel to the pelvis' at q = 0). A joint
    // that barely rolls cannot hold the torso erect in roll.
    roll_per_rad_ = m.joints()[waist_roll_].axis.x();
    if (c.waist_roll_loop && !(std::fabs(roll_per_rad_) > 0.5))
        throw std::runtime_error("stabilizer: WaistSag's axis is not a roll axis (x component " +
                                 std::to_string(roll_per_rad_) + ")");
    l_thigh_ = segment(m, legs_[0].hip, legs_[0].knee);
    l_shank_ = segment(m, legs_[0].knee, legs_[0].ankle);
    // Nominal: upright pelvis, feet flat, so shank pitch = -ankle and thigh = hip pitch.
    a_s0_ = -p.ankle_pitch;
    z0_ = l_thigh_ * std::cos(p.hip_pitch) + l_shank_ * std::cos(a_s0_);
    setpoint_ = nominal_;
    filtered_ = nominal_;
}

bool Stabilizer::adjusts(int joint) const {
    if (joint == waist_pitch_) return true;
    if (joint == waist_roll_) return c_.waist_roll_loop;
    for (const Leg& g : legs_)
        for (int j : {g.hip, g.knee, g.ankle, g.hip_roll, g.ankle_roll})
            if (j == joint) return true;
    return false;
}

int Stabilizer::slot(int joint) const {
    for (size_t i = 0; i < joints_.size(); ++i)
        if (joints_[i] == joint) return static_cast<int>(i);
    return -1;
}

void Stabilizer::update(const ImuReading& imu, const std::vector<double>& q,
                        const std::vector<double>& qd) {
    if (!c_.enabled) return;  // setpoints stay nominal: a plain position-held posture
    const Eigen::Matrix3d r = imu.attitude.toRotationMatrix();
    const double theta = body_pitch(r), phi = body_roll(r);
    const double theta_d_rate = imu.gyro.y(), phi_rate = imu.gyro.x();
    const double lim = c_.max_offset;
    auto bound = [lim](double v) { return std::clamp(v, -lim, lim); };

    std::vector<double> target = nominal_;
    const double theta_d = -bound(c_.hip_kp * theta + c_.hip_kd * theta_d_rate);
    for (const Leg& g : legs_) {
        const double a_s = theta + q[g.hip] + q[g.knee];
        const double a_s_rate = theta_d_rate + qd[g.hip] + qd[g.knee];
        double k = nominal_[slot(g.knee)], hip = nominal_[slot(g.hip)] + theta_d;
        if (c_.height_hold) {
            const double c = (z0_ - l_shank_ * std::cos(a_s)) / l_thigh_;
            const double a_t = -std::acos(std::clamp(c, -1.0, 1.0));  // thigh raked back
            k = nominal_[slot(g.knee)] + bound(a_s - a_t - nominal_[slot(g.knee)]);
            hip = nominal_[slot(g.hip)] + bound(a_t - theta_d - nominal_[slot(g.hip)]);
        }
        target[slot(g.knee)] = k;
        target[slot(g.hip)] = hip;
        target[slot(g.ankle)] =
            nominal_[slot(g.ankle)] + bound(c_.ankle_kp * (a_s - a_s0_) + c_.ankle_kd * a_s_rate);
        const double roll = bound(c_.lateral_kp * phi + c_.lateral_kd * phi_rate);
        target[slot(g.ankle_roll)] = nominal_[slot(g.ankle_roll)] + roll;
        target[slot(g.hip_roll)] = nominal_[slot(g.hip_roll)] + roll;
    }
    target[slot(waist_pitch_)] =
        nominal_[slot(waist_pitch_)] - std::clamp(c_.waist_kp * theta + c_.waist_kd * theta_d_rate,
                                                  -c_.waist_max_offset, c_.waist_max_offset);
    // Roll as pitch: torso roll ~ phi + roll_per_rad_ q_r, so q_r* = -(Kr phi + Dr phi') /
    // roll_per_rad_ cancels the pelvis roll (bounded inside the joint's limit).
    if (c_.waist_roll_loop)
        target[slot(waist_roll_)] =
            nominal_[slot(waist_roll_)] -
            std::clamp((c_.waist_roll_kp * phi + c_.waist_roll_kd * phi_rate) / roll_per_rad_,
                       -c_.waist_roll_max_offset, c_.waist_roll_max_offset);
    for (size_t i = 0; i < target.size(); ++i) {
        filtered_[i] = first_ ? target[i] : filtered_[i] + alpha_ * (target[i] - filtered_[i]);
        setpoint_[i] = filtered_[i];
    }
    first_ = false;
}

}  // namespace wb::sim
