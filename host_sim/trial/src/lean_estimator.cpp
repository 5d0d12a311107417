// lean_estimator.cpp - see lean_estimator.hpp.
#include "wb/trial/lean_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <wallbrace/robot_state_t.hpp>

#include "wb/sim/simulator.hpp"
#include "wb/sim/stabilizer.hpp"

namespace wb::trial {

namespace {

// First-order low-pass coefficient per sample of dt at corner hz (backward Euler).
double lowpass(double hz, double dt) {
    const double w = 2 * M_PI * hz * dt;
    return w / (1 + w);
}

int need_joint(const sim::RobotModel& m, const char* name) {
    const int j = m.joint_index(name);
    if (j < 0) throw std::runtime_error(std::string("lean estimator: model has no joint ") + name);
    return j;
}

}  // namespace

const char* lean_source_name(LeanSource s) {
    switch (s) {
        case LeanSource::kCapturePoint: return "capture_point";
        case LeanSource::kCom: return "com";
        case LeanSource::kShoulderCapture: return "shoulder_capture";
    }
    return "?";
}

bool lean_source_from_name(const std::string& name, LeanSource* s) {
    if (name == "capture_point") *s = LeanSource::kCapturePoint;
    else if (name == "com") *s = LeanSource::kCom;
    else if (name == "shoulder_capture") *s = LeanSource::kShoulderCapture;
    else return false;
    return true;
}

LeanEstimator::LeanEstimator(const LeanEstimatorConfig& c) : c_(c) {
    if (!(c.com_height > 0)) throw std::invalid_argument("lean estimator: h must be > 0");
    model_ = sim::RobotModel::load(c.model_path.empty() ? sim::default_model_path() : c.model_path);
    const char* soles[2] = {"r_sole", "l_sole"};
    for (int i = 0; i < 2; ++i) {
        const sim::Frame& f = model_.frame(soles[i]);
        soles_[i].body = f.body;
        soles_[i].pose = f.pose;
    }
    shoulder_joint_ = {need_joint(model_, "RShSag"), need_joint(model_, "LShSag")};
    arm_plane_joint_ = {need_joint(model_, "RShLat"), need_joint(model_, "LShLat")};
    wrist_ = {model_.frame("r_wrist"), model_.frame("l_wrist")};
    wall_h_ = Eigen::Vector3d(std::cos(c.wall_yaw), std::sin(c.wall_yaw), 0);
    torso_ = model_.body_index("DWYTorso");
    if (torso_ < 0) throw std::runtime_error("lean estimator: model has no DWYTorso");
}

std::vector<double> LeanEstimator::joint_angles(const wallbrace::robot_state_t& s) const {
    std::vector<double> q(model_.joints().size(), 0.0);
    for (size_t i = 0; i < joint_of_message_.size(); ++i)
        if (joint_of_message_[i] >= 0) q[joint_of_message_[i]] = s.q[i];
    return q;
}

const LeanEstimate& LeanEstimator::update(const wallbrace::robot_state_t& s) {
    if (s.joint_names != names_cache_) {
        names_cache_ = s.joint_names;
        joint_of_message_.assign(s.joint_names.size(), -1);
        for (size_t i = 0; i < s.joint_names.size(); ++i)
            joint_of_message_[i] = model_.joint_index(s.joint_names[i]);
    }
    const double t = static_cast<double>(s.utime) * 1e-6;
    // Every link relative to the pelvis, in world axes (the IMU attitude).
    Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
    root.linear() = Eigen::Quaterniond(s.imu_quat[0], s.imu_quat[1], s.imu_quat[2], s.imu_quat[3])
                        .normalized()
                        .toRotationMatrix();
    fk_ = model_.forward_kinematics(joint_angles(s), root);
    const std::vector<Eigen::Isometry3d>& fk = fk_;
    auto corners = [&](int i) {
        const Eigen::Isometry3d sole = fk[soles_[i].body] * soles_[i].pose;
        std::array<Eigen::Vector3d, 4> c;
        const double xs[2] = {c_.toe, c_.heel}, ys[2] = {c_.half_width, -c_.half_width};
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) c[2 * a + b] = sole * Eigen::Vector3d(xs[a], ys[b], 0);
        return c;
    };
    std::array<std::array<Eigen::Vector3d, 4>, 2> rel{corners(0), corners(1)};
    if (!primed_) {
        // The start: the pelvis at the origin, the soles flat where the kinematics put them.
        for (int i = 0; i < 2; ++i) soles_[i].start = rel[i];
    }
    // The pelvis in the start frame, from each sole's lowest corners (no slip), both soles
    // averaged.
    Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
    for (int i = 0; i < 2; ++i) {
        double low = rel[i][0].z();
        for (const auto& p : rel[i]) low = std::min(low, p.z());
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        int n = 0;
        for (int k = 0; k < 4; ++k) {
            if (rel[i][k].z() > low + c_.contact_band) continue;
            sum += soles_[i].start[k] - rel[i][k];
            ++n;
        }
        pelvis += sum / n;
    }
    pelvis /= 2;

    Eigen::Vector3d com = Eigen::Vector3d::Zero();
    double mass = 0;
    for (size_t b = 0; b < model_.bodies().size(); ++b) {
        const sim::Body& body = model_.bodies()[b];
        com += body.mass * (fk[b] * body.com);
        mass += body.mass;
    }
    com = pelvis + com / mass;
    // The sole plane (the floor) at the start is z of the start corners.
    const double floor_z = 0.5 * (soles_[0].start[0].z() + soles_[1].start[0].z());

    const double dt = primed_ ? t - e_.t : 0;
    LeanEstimate& e = e_;
    // The shoulder axes (the frame of eq. 13: the wall distance L is the shoulders').
    std::array<Eigen::Vector3d, 2> shoulder;
    for (int a = 0; a < 2; ++a)
        shoulder[a] = pelvis + fk[model_.joints()[shoulder_joint_[a]].child].translation();
    const Eigen::Vector3d mid = 0.5 * (shoulder[0] + shoulder[1]);
    if (primed_ && dt > 0) {
        const double a = lowpass(c_.velocity_hz, dt);
        e.com_velocity += a * ((com - com_prev_) / dt - e.com_velocity);
        const Eigen::Vector3d v_prev = e.shoulder_velocity;
        e.shoulder_velocity += a * ((mid - shoulder_prev_) / dt - e.shoulder_velocity);
        e.shoulder_acceleration += lowpass(c_.acceleration_hz, dt) *
                                   ((e.shoulder_velocity - v_prev) / dt - e.shoulder_acceleration);
    }
    com_prev_ = com;
    shoulder_prev_ = mid;
    e.t = t;
    e.com = com;
    e.shoulder = mid;
    e.omega0 = std::sqrt(c_.gravity / std::max(com.z() - floor_z, 0.05));
    // eq. 1 along the wall's normal n_h: the travel toward the wall in the floor plane
    e.capture_point = wall_h_.dot(com + e.com_velocity / e.omega0);
    double x = e.capture_point;
    if (c_.source == LeanSource::kCom) x = wall_h_.dot(com);
    if (c_.source == LeanSource::kShoulderCapture)
        x = wall_h_.dot(mid + e.shoulder_velocity / e.omega0);
    if (!primed_) travel0_ = x;
    e.travel = x - travel0_;
    e.theta = std::atan(e.travel / c_.com_height);  // eq. 1: the lean of the LIPM

    // The torso frame (the arms' sagittal frame, eq. 13) and the wall in it, per shoulder.
    const Eigen::Matrix3d torso = fk[torso_].linear();
    torso_rot_ = torso;
    e.torso_pitch = sim::body_pitch(torso);
    const Eigen::Vector3d xs = torso.col(0), zs = torso.col(2);
    if (!primed_) {
        // The wall: n_h . (p - s0) = rho + mu (p_z - s0_z) around the start shoulder axes'
        // midpoint s0, as the simulation defines it (yaw 0: x = mu z + rho of eq. 14); unit
        // normal toward the robot.
        const Eigen::Vector3d s0 = 0.5 * (shoulder[0] + shoulder[1]);
        const double k = std::sqrt(1 + c_.wall_mu * c_.wall_mu);
        wall_n_ = (Eigen::Vector3d(0, 0, c_.wall_mu) - wall_h_) / k;
        wall_d_ = wall_n_.dot(s0 + c_.wall_distance * wall_h_);
    }
    for (int a = 0; a < 2; ++a) {
        // Points s + X xs + Z zs of the arm's plane on the wall: X (n.xs) + Z (n.zs) = d - n.s.
        const double nx = wall_n_.dot(xs), nz = wall_n_.dot(zs);
        planner::WallMotion& w = e.wall[a];
        // a wall parallel to the arm's plane has no line in it (sagittal_wall.hpp): the last
        // one stays, and the planner does not plan that arm for it
        if (!(std::fabs(nx) > 1e-9)) continue;
        w.normal_in_plane = std::hypot(nx, nz);
        // in the arm's plane, through its shoulder roll joint (the frame's origin: the pitch
        // axis, which passes through it): the hand's plane when the roll is at 0
        const Eigen::Vector3d plane_point =
            pelvis + fk[model_.joints()[arm_plane_joint_[a]].child].translation();
        const double rho = (wall_d_ - wall_n_.dot(plane_point)) / nx;
        const double mu = -nz / nx;
        if (primed_ && dt > 0) {
            const double av = lowpass(c_.velocity_hz, dt), aa = lowpass(c_.acceleration_hz, dt);
            w.rho_rate += av * ((rho - rho_prev_[a]) / dt - w.rho_rate);
            w.rho_accel += aa * ((w.rho_rate - rho_rate_prev_[a]) / dt - w.rho_accel);
            w.mu_rate += av * ((mu - mu_prev_[a]) / dt - w.mu_rate);
        }
        rho_prev_[a] = rho;
        rho_rate_prev_[a] = w.rho_rate;
        mu_prev_[a] = mu;
        w.rho = rho;
        w.mu = mu;
    }
    // The landing (impact.hpp): the robot turning about its soles' front edge, the y line at the
    // toes' mean x on the floor.
    double toe = 0;
    for (int i = 0; i < 2; ++i) {
        const Eigen::Isometry3d sole = fk[soles_[i].body] * soles_[i].pose;
        toe += 0.5 * (pelvis + sole * Eigen::Vector3d(c_.toe, 0, 0)).x();
    }
    double inertia = 0;
    for (size_t b = 0; b < model_.bodies().size(); ++b) {
        const sim::Body& body = model_.bodies()[b];
        const Eigen::Vector3d c = pelvis + fk[b] * body.com;
        const Eigen::Matrix3d R = fk[b].linear();
        inertia += body.mass * ((c.x() - toe) * (c.x() - toe) + (c.z() - floor_z) * (c.z() - floor_z)) +
                   (R * body.inertia * R.transpose())(1, 1);
    }
    e.pivot_inertia = inertia;
    e.approach_speed = -wall_n_.dot(e.shoulder_velocity);
    e.shoulder_height = mid.z() - floor_z;
    e.clearance = wall_n_.dot(mid) - wall_d_ - c_.trunk_front;
    for (int a = 0; a < 2; ++a)
        e.hand_height[a] = (pelvis + fk[wrist_[a].body] * wrist_[a].pose.translation()).z() -
                           floor_z;
    e.valid = true;
    primed_ = true;
    return e;
}

}  // namespace wb::trial
