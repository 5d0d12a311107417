// summary.cpp - see summary.hpp.
#include "wb/trial/summary.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <wallbrace/planner_status_t.hpp>
#include <wallbrace/robot_state_t.hpp>

#include "wb/sim/sea.hpp"
#include "wb/sim/simulator.hpp"
#include "wb/planner/norm.hpp"

namespace wb::trial {

StateRecord::StateRecord(const sim::ScenarioConfig& cfg) : cfg_(cfg) {}

WallForce wall_force_components(const Eigen::Vector3d& f, double incline, double yaw) {
  // The wall's normal toward the robot, n = (mu z - n_h) / sqrt(1 + mu^2) with n_h = (cos yaw,
  // sin yaw, 0); t1 = z in the wall plane (up the wall); t2 = n x t1 (lateral), as the
  // simulation's contact model sets them (host_sim/sim README "Walls").
  const double k = std::sqrt(1 + incline * incline);
  const Eigen::Vector3d n(-std::cos(yaw) / k, -std::sin(yaw) / k, incline / k);
  const Eigen::Vector3d t1 = (Eigen::Vector3d::UnitZ() - n.z() * n).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  return {f.dot(n), f.dot(t1), f.dot(t2)};
}

bool inside_friction_pyramid(const WallForce& w, double mu) {
  const double cap = mu * std::max(w.normal, 0.0);
  return std::max(std::fabs(w.up), std::fabs(w.lateral)) <= cap + 1e-6 + 1e-3 * cap;
}

void StateRecord::on_state(const wallbrace::robot_state_t& s) {
  ++n_;
  t_ = static_cast<double>(s.utime) * 1e-6;
  pelvis_.add(s.pelvis_pitch);
  torso_.add(s.torso_pitch);
  torso_roll_.add(std::fabs(s.torso_roll));  // either side
  final_torso_roll_ = s.torso_roll;
  if (s.joint_names != names_) {
    names_ = s.joint_names;
    saturated_.assign(names_.size(), 0);
  }
  for (size_t j = 0; j < names_.size(); ++j) {
    if (names_[j] == "WaistLat") {
      max_waist_flex_ = std::max(max_waist_flex_, s.q[j]);
      max_waist_ext_ = std::max(max_waist_ext_, -s.q[j]);
    }
    const double e = s.joint_effort[j];
    if (e > 0 && std::fabs(s.tau[j]) >= e * (1 - 1e-6)) ++saturated_[j];
  }
  for (int k = 0; k < sim::kNumNodes; ++k) {
    const char* name = sim::node_joint_name(k + 1);
    for (size_t j = 0; j < names_.size(); ++j)
      if (s.drive_saturation[k] != 0 && names_[j] == name) ++saturated_[j];
    const sim::DriveLimits lim = sim::drive_envelope(cfg_.sea, s.drive_speed[k]);
    const double tol = 1e-9 * (1 + std::fabs(s.motor_torque[k]));
    if (s.motor_torque[k] < lim.lo - tol || s.motor_torque[k] > lim.hi + tol) ++envelope_violations_;
  }
  for (int h = 0; h < 2; ++h) {
    const double* f = s.hand_force[h];
    peak_force_[h] = std::max(peak_force_[h], std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
    const Eigen::Vector3d wf(s.hand_wall_force[h][0], s.hand_wall_force[h][1],
                             s.hand_wall_force[h][2]);
    const WallForce w = wall_force_components(wf, cfg_.wall.incline, cfg_.wall.yaw);
    peak_normal_[h] = std::max(peak_normal_[h], w.normal);
    peak_tangential_[h] = std::max(peak_tangential_[h], std::hypot(w.up, w.lateral));
    if (wf.norm() > 0 && !inside_friction_pyramid(w, cfg_.wall.friction)) ++friction_violations_;
    peak_foot_[h] = std::max(peak_foot_[h], s.foot_force[h][2]);
  }
  sim_violations_ += s.friction_violations;
  redos_ += s.friction_redos;
  // the arm links but the hands on a wall: the stretches and the peak
  const double fa = std::sqrt(s.arm_wall_force[0] * s.arm_wall_force[0] +
                              s.arm_wall_force[1] * s.arm_wall_force[1] +
                              s.arm_wall_force[2] * s.arm_wall_force[2]);
  peak_arm_wall_ = std::max(peak_arm_wall_, fa);
  const double t = static_cast<double>(s.utime) * 1e-6;
  if (fa > 0) {
    if (arm_on_wall_.empty() || !arm_touching_) arm_on_wall_.push_back({t, t});
    arm_on_wall_.back()[1] = t;
  }
  arm_touching_ = fa > 0;
}

std::vector<std::pair<std::string, double>> StateRecord::drive_saturation() const {
  std::vector<std::pair<std::string, double>> out;
  for (size_t j = 0; j < names_.size(); ++j)
    out.emplace_back(names_[j], n_ ? static_cast<double>(saturated_[j]) / n_ : 0.0);
  return out;
}

namespace {

using Json = nlohmann::ordered_json;  // keys in the order written

// A time that may not have happened: null when negative.
// Sim times to the microsecond, the clock's resolution (LCM utime): the planner's cycle times
// are sums of 2 ms steps, whose binary rounding would print 0.9259999999999999 for 0.926.
double sim_time(double t) { return std::round(t * 1e6) / 1e6; }
Json maybe_time(double t) { return t < 0 ? Json() : Json(sim_time(t)); }

std::string dump(const Json& j) { return j.dump(-1, ' ', false, Json::error_handler_t::replace); }

}  // namespace

std::string sim_summary_json(const StateRecord& r, const sim::FallStatus& fall) {
  Json w;
  w["fell"] = fall.fallen;
  w["fall_reason"] = fall.fallen ? Json(fall.reason) : Json();
  w["fall_time_s"] = maybe_time(fall.fallen ? fall.time : -1);
  w["duration_s"] = r.duration();
  w["max_pelvis_pitch_rad"] = r.count() ? r.pelvis_pitch().max : 0.0;
  w["final_pelvis_pitch_rad"] = r.pelvis_pitch().final;
  w["max_torso_pitch_rad"] = r.count() ? r.torso_pitch().max : 0.0;
  w["final_torso_pitch_rad"] = r.torso_pitch().final;
  w["max_abs_torso_roll_rad"] = r.count() ? r.torso_roll_magnitude().max : 0.0;
  w["final_torso_roll_rad"] = r.final_torso_roll();
  w["max_waist_flexion_rad"] = r.max_waist_flexion();
  w["max_waist_extension_rad"] = r.max_waist_extension();
  w["peak_hand_force_N"]["right"] = r.peak_hand_force()[0];
  w["peak_hand_force_N"]["left"] = r.peak_hand_force()[1];
  for (int h = 0; h < 2; ++h) {
    Json& f = w["peak_hand_wall_force_N"][h == 0 ? "right" : "left"];
    f["normal"] = r.peak_hand_normal()[h];
    f["tangential"] = r.peak_hand_tangential()[h];
  }
  Json& ph = w["physics"];
  ph["friction_model"] = "pyramid";
  ph["wall_friction"] = r.config().wall.friction;
  ph["floor_friction"] = r.config().contact.floor_friction;
  ph["friction_violations"] = r.friction_violations();
  ph["friction_violation_points_sim"] = r.friction_violation_points();
  ph["friction_redos"] = r.friction_redos();
  ph["drive_envelope_violations"] = r.drive_envelope_violations();
  ph["drive_saturation"] = Json::object();
  for (const auto& [name, frac] : r.drive_saturation())
    if (frac > 0) ph["drive_saturation"][name] = frac;
  ph["peak_foot_force_N"]["right"] = r.peak_foot_force()[0];
  ph["peak_foot_force_N"]["left"] = r.peak_foot_force()[1];
  ph["arm_links_on_wall_s"] = Json::array();
  for (const auto& span : r.arm_links_on_wall()) ph["arm_links_on_wall_s"].push_back(span);
  ph["peak_arm_link_wall_force_N"] = r.peak_arm_link_wall_force();
  w["states"] = r.count();
  return dump(w);
}

std::string planner_summary_json(const PlannerNode& p) {
  const PlannerRecord& r = p.record();
  const wallbrace::planner_status_t& st = p.status();
  Json w;
  w["theta_th_rad"] = p.planner().threshold();
  w["trigger_time_s"] = maybe_time(r.trigger_time);
  w["contact_time_s"]["right"] = maybe_time(r.contact_time[0]);
  w["contact_time_s"]["left"] = maybe_time(r.contact_time[1]);
  if (!r.optimized) {
    w["optimization"] = nullptr;
  } else {
    const planner::Result& o = r.result;
    Json& j = w["optimization"];
    j["method"] = planner::method_name(o.method);
    j["norm"] = planner::norm_name(o.norm);
    j["status"] = planner::status_name(o.status);
    j["feasible"] = o.feasible;
    j["fallback"] = o.fallback;
    j["q"] = {o.q[0], o.q[1]};
    j["q_urdf"] = {o.q_urdf[0], o.q_urdf[1]};
    j["k_qi"] = {o.k_qi[0], o.k_qi[1]};
    j["k_q"] = {o.k_q[0], o.k_q[1]};
    j["cost"] = o.cost;
    j["solve_time_us"] = o.solve_time_us;
  }
  w["max_lean_rad"] = r.max_lean;
  for (int arm = 0; arm < 2; ++arm) {
    Json& fp = w["final_plan"][arm == 0 ? "right" : "left"];
    if (r.contact_time[arm] < 0) {
      fp = nullptr;
      continue;
    }
    const planner::Result& f = r.final_plan[arm];
    fp["plans"] = r.plans[arm];
    fp["q_urdf"] = {f.q_urdf[0], f.q_urdf[1]};
    fp["hand"] = {f.hand[0], f.hand[1]};
    fp["k_qi"] = {f.k_qi[0], f.k_qi[1]};
  }
  for (int arm = 0; arm < 2; ++arm) {
    const char* name = arm == 0 ? "right" : "left";
    w["alpha_range"][name] =
        r.alpha_max[arm] < 0 ? Json() : Json({r.alpha_min[arm], r.alpha_max[arm]});
    // the in-contact cycles with alpha at alpha_min, strictly between its bounds, at 1
    const auto& n = r.alpha_counts[arm];
    const double all = static_cast<double>(n[0] + n[1] + n[2]);
    Json& f = w["alpha_in_contact"][name];
    f["cycles"] = n[0] + n[1] + n[2];
    f["at_min"] = all > 0 ? Json(n[0] / all) : Json();
    f["between"] = all > 0 ? Json(n[1] / all) : Json();
    f["at_max"] = all > 0 ? Json(n[2] / all) : Json();
    // every contact of the hand as the planner saw it: [touched, left] (null: to the end)
    Json spans = Json::array();
    for (const auto& [t, on] : r.contact_changes[arm]) {
      if (on) spans.push_back(Json({sim_time(t), nullptr}));
      else if (!spans.empty()) spans.back()[1] = sim_time(t);
    }
    w["contacts_s"][name] = spans;
  }
  for (int k = 0; k < 4; ++k) w["rejected_frames"][std::to_string(k + 1)] = st.board_rejected[k];
  w["decode_errors"] = st.decode_errors;
  w["frames_sent"] = st.frames_sent;
  w["frames_received"] = st.frames_received;
  w["master_events"] = r.master_events;
  return dump(w);
}

}  // namespace wb::trial
