// summary.hpp - the trial's in-run bookkeeping, written as JSON by the processes at the end of
// a trial (the runner merges them into summary.json). Every figure is taken from the very
// messages the LCM log records (state messages as published, the planner's decisions), so an
// analysis of the log alone must reproduce it (tests/trial).
#pragma once

#include <array>
#include <string>

#include "wb/sim/fall.hpp"
#include "wb/trial/planner_node.hpp"

namespace wb::trial {

// Over the published WB_STATE messages: trunk pitch = the IMU (pelvis) pitch, the trigger's
// input; hand force = |hand_force| (wall and floor on the hand).
class StateRecord {
 public:
  void on_state(const wallbrace::robot_state_t& s);
  long count() const { return n_; }
  double duration() const { return t_; }
  double max_pitch() const { return max_pitch_; }
  double final_pitch() const { return final_pitch_; }
  const std::array<double, 2>& peak_hand_force() const { return peak_force_; }

 private:
  long n_ = 0;
  double t_ = 0, max_pitch_ = -1e300, final_pitch_ = 0;
  std::array<double, 2> peak_force_{{0, 0}};
};

// {"fell", "fall_reason", "fall_time_s", "duration_s", "max_trunk_pitch_rad",
//  "final_trunk_pitch_rad", "peak_hand_force_N": {"right", "left"}, "states"}
std::string sim_summary_json(const StateRecord& r, const sim::FallStatus& fall);
// {"theta_th_rad", "trigger_time_s", "contact_time_s": {...}, "optimization": {...} | null,
//  "alpha_range": {"right": [min, max] | null, ...}, "rejected_frames": {"1".."4"},
//  "decode_errors", "frames_sent", "frames_received", "master_events": [...]}
std::string planner_summary_json(const PlannerNode& p);

}  // namespace wb::trial
