// can_master.hpp - the planner's side of the robot bus: enables the boards, sends setpoints and
// alpha with the end-to-end counters and CRC, decodes telemetry and heartbeats, watches the
// boards' health, in simulation time.
//
// Health policy (logged as events):
//   - a board is MISSING when no heartbeat arrived for heartbeat_timeout_s (default 0.35 s:
//     three and a half heartbeat periods); it is FAULTED when its heartbeat reports FAULT, SAFE
//     when it reports SAFE;
//   - an arm is usable only while both its boards are present and neither is FAULT or SAFE;
//     for an unusable arm the master stops sending setpoints and alpha (its boards' watchdogs then
//     take them to SAFE, the documented soft, damped hold) and logs why; the other arm goes on;
//   - the master never clears a fault by itself: SAFE and FAULT latch on the boards until the
//     trial logic (or an operator) calls clear_fault();
//   - feed_enabled(false) stops all setpoint traffic, e.g. when the planner's own inputs go stale
//     (the master feeds the watchdogs only while the planner is healthy).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

extern "C" {
#include "wb_bus.h"
}

namespace wb {

enum class BoardState : int { Boot = 0, Disabled = 1, Enabled = 2, Safe = 3, Fault = 4 };

struct JointSetpoint {
  double q_d = 0;      // rad
  double k_qi = 0;     // optimized active stiffness, Nm/rad
  double c = 0.03;     // damping constant, s
  double tau_cap = 50; // Nm
};

struct JointTelemetry {
  double t = -1;  // sim time of the last TELEM_A
  double q = 0, th_m = 0, q_dot = 0, tau_s = 0;
  double k_q = 0, k_qi = 0, tau_m = 0;
  int state = 0, limits = 0;
  uint64_t count = 0;
};

struct BoardHealth {
  double last_heartbeat = -1;
  int state = 0, faults = 0, rejected = 0, last_reject = 0, proto_hash = -1;
  bool missing = true;
};

struct MasterEvent {
  double t;
  std::string what;
};

class CanMaster {
 public:
  // nodes: the joint nodes on this bus (1..4).
  CanMaster(wb_bus* bus, std::vector<int> nodes, double heartbeat_timeout_s = 0.35);

  void enable(int node = 0);       // 0 = broadcast
  void disable(int node = 0);
  void hold(int node = 0);
  void clear_fault(int node = 0);
  // Setpoint to one joint; throws std::invalid_argument for NaN (the field is named). Skipped
  // (returns false) when the joint's arm is not usable or feeding is off.
  bool send_setpoint(int node, const JointSetpoint& sp);
  // Alpha to both joints of an arm (group 0 right: nodes 1, 2; group 1 left: nodes 3, 4).
  bool send_alpha(int group, double alpha);
  void feed_enabled(bool on) { feed_ = on; }

  // Drains the bus, updates telemetry and health at sim time t.
  void poll(double t);

  const JointTelemetry& telemetry(int node) const { return tel_.at(node); }
  const BoardHealth& health(int node) const { return health_.at(node); }
  bool arm_usable(int group) const;
  std::vector<MasterEvent> take_events();
  uint64_t frames_sent() const { return sent_; }
  uint64_t frames_received() const { return received_; }
  uint64_t decode_errors() const { return decode_errors_; }

 private:
  void send(const wb_can_frame& f);
  void mode(int node, int cmd);
  void log(const std::string& what);
  static int group_of(int node) { return node <= 2 ? 0 : 1; }

  wb_bus* bus_;
  std::vector<int> nodes_;
  double hb_timeout_;
  double now_ = 0;
  bool feed_ = true;
  std::array<uint8_t, 5> ctr_mode_{}, ctr_sp_{};
  std::array<uint8_t, 2> ctr_alpha_{};
  std::array<JointTelemetry, 5> tel_{};
  std::array<BoardHealth, 5> health_{};
  std::array<bool, 2> arm_ok_{{true, true}};
  std::vector<MasterEvent> events_;
  uint64_t sent_ = 0, received_ = 0, decode_errors_ = 0;
};

}  // namespace wb
