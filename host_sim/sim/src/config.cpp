// config.cpp - describe(): the expanded scenario as text, every field, fixed key order.
#include "wb/sim/config.hpp"

#include <cstdio>
#include <sstream>

namespace wb::sim {

const char* to_string(PushPoint p) {
    switch (p) {
        case PushPoint::BothShoulders: return "both_shoulders";
        case PushPoint::RightShoulder: return "right_shoulder";
        case PushPoint::LeftShoulder: return "left_shoulder";
        case PushPoint::Trunk: return "trunk";
    }
    return "?";
}

const char* to_string(Stepper s) {
    return s == Stepper::Tree ? "tree" : s == Stepper::Dantzig ? "dantzig" : "quick";
}

namespace {

// %.17g round-trips a double exactly, so the log text reproduces the run.
std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

}  // namespace

std::string describe(const ScenarioConfig& c) {
    std::ostringstream o;
    o << "model_path = \"" << c.model_path << "\"\n"
      << "step = " << num(c.step) << "\nduration = " << num(c.duration)
      << "\ngravity = " << num(c.gravity) << "\nseed = " << c.seed
      << "\nfixed_base = " << (c.fixed_base ? "true" : "false")
      << "\npublish_rate = " << num(c.publish_rate) << "\n";
    // Every wall: the primary as [wall], each further one as an [[extra_wall]] table.
    auto wall = [&o](const char* header, const WallConfig& w) {
        o << header << "\nenabled = " << (w.enabled ? "true" : "false")
          << "\ndistance = " << num(w.distance) << "\nincline = " << num(w.incline)
          << "\nfriction = " << num(w.friction) << "\nyaw = " << num(w.yaw) << "\n";
    };
    wall("[wall]", c.wall);
    for (const WallConfig& w : c.extra_walls) wall("[[extra_wall]]", w);
    o << "[contact]\nstiffness = " << num(c.contact.stiffness)
      << "\ndamping = " << num(c.contact.damping)
      << "\nfloor_friction = " << num(c.contact.floor_friction)
      << "\nmax_points = " << c.contact.max_points << "\n";
    const SeaConfig& s = c.sea;
    o << "[sea]\nmotor_inertia = " << num(s.motor_inertia) << "\nfriction = " << num(s.friction)
      << "\ngear_ratio = " << num(s.gear_ratio) << "\ntorque_constant = " << num(s.torque_constant)
      << "\nwinding_resistance = " << num(s.winding_resistance)
      << "\nvoltage_max = " << num(s.voltage_max) << "\ncurrent_max = " << num(s.current_max)
      << "\ngear_torque_limit = " << num(s.gear_torque_limit)
      << "\nspring_stiffness = " << num(s.spring_stiffness)
      << "\nspring_damping = " << num(s.spring_damping)
      << "\nlink_counts_per_rev = " << s.link_counts_per_rev
      << "\nmotor_counts_per_rev = " << s.motor_counts_per_rev
      << "\nlink_offset = " << s.link_offset << "\nmotor_offset = " << s.motor_offset << "\n";
    const ServoConfig& v = c.servo;
    o << "[servo]\nleg_stiffness = " << num(v.leg_stiffness)
      << "\nleg_damping = " << num(v.leg_damping)
      << "\narm_hold_stiffness = " << num(v.arm_hold_stiffness)
      << "\narm_hold_damping = " << num(v.arm_hold_damping)
      << "\nstop_stiffness = " << num(v.stop_stiffness)
      << "\nstop_damping = " << num(v.stop_damping)
      << "\nurdf_damping = " << (v.urdf_damping ? "true" : "false") << "\n";
    const StabilizerConfig& b = c.stabilizer;
    o << "[stabilizer]\nenabled = " << (b.enabled ? "true" : "false")
      << "\nfilter_hz = " << num(b.filter_hz) << "\nankle_kp = " << num(b.ankle_kp)
      << "\nankle_kd = " << num(b.ankle_kd) << "\nlateral_kp = " << num(b.lateral_kp)
      << "\nlateral_kd = " << num(b.lateral_kd) << "\nhip_kp = " << num(b.hip_kp)
      << "\nhip_kd = " << num(b.hip_kd) << "\nmax_offset = " << num(b.max_offset)
      << "\nheight_hold = " << (b.height_hold ? "true" : "false")
      << "\nwaist_kp = " << num(b.waist_kp) << "\nwaist_kd = " << num(b.waist_kd)
      << "\nwaist_max_offset = " << num(b.waist_max_offset)
      << "\nwaist_roll_loop = " << (b.waist_roll_loop ? "true" : "false")
      << "\nwaist_roll_kp = " << num(b.waist_roll_kp)
      << "\nwaist_roll_kd = " << num(b.waist_roll_kd)
      << "\nwaist_roll_max_offset = " << num(b.waist_roll_max_offset) << "\n";
    const PostureConfig& p = c.posture;
    o << "[posture]\nhip_pitch = " << num(p.hip_pitch) << "\nknee = " << num(p.knee)
      << "\nankle_pitch = " << num(p.ankle_pitch)
      << "\nshoulder_pitch = " << num(p.shoulder_pitch)
      << "\nshoulder_roll = " << num(p.shoulder_roll)
      << "\nshoulder_yaw = " << num(p.shoulder_yaw) << "\nelbow = " << num(p.elbow) << "\n";
    const SolverConfig& q = c.solver;
    o << "[solver]\nstepper = \"" << to_string(q.stepper) << "\"\nquick_iterations = "
      << q.quick_iterations << "\nquick_sor = " << num(q.quick_sor)
      << "\nlazy_drive_bounds = " << (q.lazy_drive_bounds ? "true" : "false")
      << "\nrigid_joints = [";
    for (size_t i = 0; i < q.rigid_joints.size(); ++i)
        o << (i ? ", " : "") << "\"" << q.rigid_joints[i] << "\"";
    o << "]\n";
    for (const PushConfig& u : c.pushes) {
        o << "[[push]]\nstart = " << num(u.start) << "\nduration = " << num(u.duration)
          << "\nmagnitude = " << num(u.magnitude) << "\ndirection = [" << num(u.direction[0])
          << ", " << num(u.direction[1]) << ", " << num(u.direction[2]) << "]\nramp = "
          << num(u.ramp) << "\npoint = \"" << to_string(u.point) << "\"\n";
    }
    return o.str();
}

}  // namespace wb::sim
