// state_publisher.cpp - Simulator -> wallbrace LCM messages.
#include "wb/sim/state_publisher.hpp"

#include <cmath>
#include <stdexcept>
#include <wallbrace/push_event_t.hpp>
#include <wallbrace/robot_state_t.hpp>
#include <wallbrace/trial_config_t.hpp>

namespace wb::sim {

namespace {

int64_t to_us(double t) { return std::llround(t * 1e6); }

void put3(double* d, const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) d[i] = v[i];
}

void put_quat(double* d, const Eigen::Quaterniond& q) {
    d[0] = q.w();
    d[1] = q.x();
    d[2] = q.y();
    d[3] = q.z();
}

}  // namespace

wallbrace::robot_state_t make_state_message(const Simulator& sim, int64_t seq) {
    const RobotTruth t = sim.truth();
    wallbrace::robot_state_t m{};
    m.utime = to_us(t.time);
    m.seq = seq;
    put_quat(m.imu_quat, t.imu.attitude);
    put3(m.imu_gyro, t.imu.gyro);
    m.pelvis_pitch = t.pelvis_pitch;
    m.pelvis_roll = t.pelvis_roll;
    m.torso_pitch = t.torso_pitch;
    m.torso_roll = t.torso_roll;
    put3(m.pelvis_pos, t.pelvis.translation());
    put3(m.trunk_pos, t.trunk.translation());
    put_quat(m.trunk_quat, Eigen::Quaterniond(t.trunk.linear()));
    put3(m.com, t.com);
    put3(m.com_vel, t.com_velocity);
    m.num_joints = static_cast<int32_t>(t.q.size());
    m.joint_names = sim.joint_names();
    m.q = t.q;
    m.qd = t.qd;
    m.tau = t.tau;
    m.joint_effort = t.effort;
    for (int k = 0; k < kNumNodes; ++k) {
        m.motor_angle[k] = t.motor_angle[k];
        m.motor_velocity[k] = t.motor_velocity[k];
        m.motor_command[k] = t.motor_command[k];
        m.board_state[k] = static_cast<int8_t>(t.board_state[k]);
        m.motor_torque[k] = t.motor_torque[k];
        m.drive_speed[k] = t.drive_speed[k];
        m.drive_saturation[k] = static_cast<int8_t>(t.drive_saturation[k]);
    }
    const ContactForces& f = t.contacts;
    const int hands[2] = {static_cast<int>(Part::RightHand), static_cast<int>(Part::LeftHand)};
    const int feet[2] = {static_cast<int>(Part::RightFoot), static_cast<int>(Part::LeftFoot)};
    for (int i = 0; i < 2; ++i) {
        put3(m.hand_pos[i], t.hand[i]);
        put3(m.hand_force[i], f.wall[hands[i]] + f.floor[hands[i]]);
        put3(m.hand_wall_force[i], f.wall[hands[i]]);
        put3(m.foot_force[i], f.floor[feet[i]] + f.wall[feet[i]]);
    }
    put3(m.arm_wall_force, f.wall[static_cast<int>(Part::Arm)]);
    put3(m.trunk_wall_force, f.wall[static_cast<int>(Part::Trunk)]);
    m.friction_violations = f.friction_violations;
    m.friction_redos = f.friction_redos;
    m.max_friction_ratio = f.max_friction_ratio;
    m.num_points = static_cast<int32_t>(t.points.size());
    m.point_names = stick_point_names();
    m.points.resize(t.points.size());
    for (size_t i = 0; i < t.points.size(); ++i)
        m.points[i] = {t.points[i].x(), t.points[i].y(), t.points[i].z()};
    m.fallen = t.fall.fallen;
    return m;
}

StatePublisher::StatePublisher(lcm::LCM& lcm, double rate_hz, Channels ch)
    : lcm_(lcm), ch_(std::move(ch)) {
    if (!(rate_hz > 0)) throw std::invalid_argument("publish rate must be > 0");
    period_us_ = std::llround(1e6 / rate_hz);
    if (period_us_ < 1) throw std::invalid_argument("publish rate above 1 MHz");
}

void StatePublisher::publish_config(const Simulator& sim, const std::string& trial_text) {
    const ScenarioConfig& c = sim.config();
    wallbrace::trial_config_t m{};
    m.utime = to_us(sim.time());
    m.seq = config_seq_++;
    m.config_text = trial_text.empty() ? describe(c)
                                       : trial_text + "\n# simulation (wb::sim::describe)\n" +
                                             describe(c);
    m.wall_distance = c.wall.distance;
    m.wall_incline = c.wall.incline;
    m.wall_friction = c.wall.friction;
    m.floor_friction = c.contact.floor_friction;
    m.step = c.step;
    m.duration = c.duration;
    m.seed = static_cast<int64_t>(c.seed);
    m.num_pushes = static_cast<int32_t>(c.pushes.size());
    m.wall_yaw = c.wall.yaw;
    m.num_extra_walls = static_cast<int32_t>(c.extra_walls.size());
    for (const WallConfig& w : c.extra_walls)
        m.extra_walls.push_back({w.distance, w.yaw, w.incline, w.friction});
    publish(&lcm_, log_, ch_.config, m);
}

bool StatePublisher::on_step(const Simulator& sim) {
    for (const PushEvent& e : sim.push_events()) {
        const PushConfig& p = sim.config().pushes.at(static_cast<size_t>(e.index));
        wallbrace::push_event_t m{};
        m.utime = to_us(e.time);
        m.seq = push_seq_++;
        m.index = e.index;
        m.started = e.started;
        Eigen::Vector3d d(p.direction[0], p.direction[1], p.direction[2]);
        if (d.norm() > 0) d.normalize();
        put3(m.force, p.magnitude * d);
        m.duration = p.duration;
        m.point = to_string(p.point);
        publish(&lcm_, log_, ch_.push, m);
    }
    const int64_t now = to_us(sim.time());
    if (now < next_us_) return false;
    const wallbrace::robot_state_t m = make_state_message(sim, state_seq_++);
    publish(&lcm_, log_, ch_.state, m);
    if (hook_) hook_(m);
    while (next_us_ <= now) next_us_ += period_us_;
    return true;
}

}  // namespace wb::sim
