// summary.hpp - the trial's in-run bookkeeping, written as JSON by the processes at the end of
// a trial (the runner merges them into summary.json). Every figure is taken from the very
// messages the LCM log records (state messages as published, the planner's decisions), so an
// analysis of the log alone must reproduce it (tests/trial).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "wb/sim/config.hpp"
#include "wb/sim/fall.hpp"
#include "wb/trial/planner_node.hpp"

namespace wb::trial {

// Over the published WB_STATE messages: the pelvis (IMU) and torso pitch, the waist pitch
// joint, the hand forces (total, and the wall's split into normal and tangential), and the
// physics block: samples where a hand's wall force lies outside the friction pyramid, the
// simulation's own per-point count, samples where a drive's realized torque lies outside its
// envelope (recomputed from the logged drive speed), the fraction of samples each drive is
// saturated, the peak vertical foot force.
class StateRecord {
 public:
  explicit StateRecord(const sim::ScenarioConfig& cfg);
  void on_state(const wallbrace::robot_state_t& s);
  long count() const { return n_; }
  double duration() const { return t_; }
  struct Extreme {
    double max = -1e300, final = 0;
    void add(double v) { max = std::max(max, v), final = v; }
  };
  const Extreme& pelvis_pitch() const { return pelvis_; }
  const Extreme& torso_pitch() const { return torso_; }
  const Extreme& torso_roll_magnitude() const { return torso_roll_; }  // of |torso roll|
  double final_torso_roll() const { return final_torso_roll_; }
  // the waist pitch joint (URDF WaistLat): flexion = forward (positive), extension = backward
  double max_waist_flexion() const { return max_waist_flex_; }
  double max_waist_extension() const { return max_waist_ext_; }
  const std::array<double, 2>& peak_hand_force() const { return peak_force_; }
  const std::array<double, 2>& peak_hand_normal() const { return peak_normal_; }
  const std::array<double, 2>& peak_hand_tangential() const { return peak_tangential_; }
  const std::array<double, 2>& peak_foot_force() const { return peak_foot_; }
  // the arm links but the hands on a wall (robot_state_t arm_wall_force): [first, last] state
  // time of each stretch with a force, and the peak force [N]
  const std::vector<std::array<double, 2>>& arm_links_on_wall() const { return arm_on_wall_; }
  double peak_arm_link_wall_force() const { return peak_arm_wall_; }
  long friction_violations() const { return friction_violations_; }
  long friction_violation_points() const { return sim_violations_; }
  long friction_redos() const { return redos_; }
  long drive_envelope_violations() const { return envelope_violations_; }
  // per driven joint (URDF name): fraction of the samples its drive was saturated
  std::vector<std::pair<std::string, double>> drive_saturation() const;
  const sim::ScenarioConfig& config() const { return cfg_; }

 private:
  sim::ScenarioConfig cfg_;
  long n_ = 0;
  double t_ = 0;
  Extreme pelvis_, torso_, torso_roll_;
  double final_torso_roll_ = 0;
  double max_waist_flex_ = 0, max_waist_ext_ = 0;
  std::array<double, 2> peak_force_{{0, 0}}, peak_normal_{{0, 0}}, peak_tangential_{{0, 0}};
  std::array<double, 2> peak_foot_{{0, 0}};
  std::vector<std::array<double, 2>> arm_on_wall_;
  bool arm_touching_ = false;
  double peak_arm_wall_ = 0;
  long friction_violations_ = 0, sim_violations_ = 0, redos_ = 0, envelope_violations_ = 0;
  std::vector<std::string> names_;
  std::vector<long> saturated_;  // per joint of the message
};

// Friction pyramid check of one wall force f on the robot (the simulation's model, contact.hpp:
// axes t1 = up the wall, t2 = lateral, |f.t1|, |f.t2| <= mu f.n within 1 uN + 0.1%), for the
// primary wall at its incline and yaw.
struct WallForce {
    double normal, up, lateral;
};
WallForce wall_force_components(const Eigen::Vector3d& f, double incline, double yaw);
bool inside_friction_pyramid(const WallForce& w, double mu);

// {"fell", "fall_reason", "fall_time_s", "duration_s", "max_pelvis_pitch_rad",
//  "final_pelvis_pitch_rad", "max_torso_pitch_rad", "final_torso_pitch_rad",
//  "max_abs_torso_roll_rad", "final_torso_roll_rad",
//  "max_waist_flexion_rad", "max_waist_extension_rad", "peak_hand_force_N": {"right", "left"},
//  "peak_hand_wall_force_N": {"right": {"normal", "tangential"}, "left": ...},
//  "physics": {...}, "states"}
std::string sim_summary_json(const StateRecord& r, const sim::FallStatus& fall);
// {"theta_th_rad", "trigger_time_s", "contact_time_s": {...}, "optimization": {...} | null,
//  "alpha_range": {"right": [min, max] | null, ...}, "rejected_frames": {"1".."4"},
//  "decode_errors", "frames_sent", "frames_received", "master_events": [...]}
std::string planner_summary_json(const PlannerNode& p);

}  // namespace wb::trial
