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
//     (the master feeds the watchdogs only while the planner is healthy);
//   - every board-to-master frame is checked whole before it is used: DLC, each field's DBC
//     range, the CRC and the rolling counter (every board frame has both since protocol version
//     2; the checks follow the DBC's signal tables), and the sender (a node not on this bus). A rejected frame changes nothing but the node's
//     LinkStats. A node with link_reject_limit or more rejected frames within the last
//     link_window_s is UNRELIABLE, and its arm is not usable (logged with the counts) until a
//     whole window passes with fewer: a healthy bus rejects none, one hit or a board's reboot
//     (one stale counter) must not stop an arm, a flood or a failing transceiver must;
//   - a board that was ENABLED and is then LOST (reporting BOOT or DISABLED without a DISABLE
//     or CLEAR_FAULT from this master: it restarted; only missing is not lost, it may come back
//     as it was) keeps its arm out of use until it rejoins. It rejoins only through the enable sequence (set_rejoin(true); off by default):
//     once every board of the arm is present again on this protocol, reliable and not FAULT,
//     the master sends CLEAR_FAULT to the arm's SAFE boards, then ENABLE to its DISABLED ones
//     (each resent after rejoin_retry_s while the board's reported state has not followed), and
//     the arm is usable again when both report ENABLED. A board never enables itself after a
//     restart (it boots DISABLED: firmware/app/README.md), and a FAULT is never cleared here.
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
  bool unreliable = false;  // too many rejected frames from this node (see LinkStats)
};

// Board-to-master frames of one node as the master received them: accepted per type, rejected
// per reason.
struct LinkStats {
  uint64_t telem_a = 0, telem_b = 0, heartbeats = 0;  // accepted
  uint64_t length = 0;    // DLC differs from the DBC
  uint64_t range = 0;     // a field outside its DBC range (or a reserved field not 0)
  uint64_t crc = 0;       // end-to-end CRC mismatch (garbled, or sent under another ID)
  uint64_t repeated = 0;  // same rolling counter as the last accepted frame of its type
  uint64_t stale = 0;     // counter out of sequence (more than two frames lost, or a jump back)
  uint64_t unknown = 0;   // a board-to-master frame of this node, which is not on this bus
  uint64_t garbled() const { return length + range + crc; }
  uint64_t rejected() const { return garbled() + repeated + stale + unknown; }
};

struct MasterEvent {
  double t;
  std::string what;
};

class CanMaster {
 public:
  // nodes: the joint nodes on this bus (1..4).
  CanMaster(wb_bus* bus, std::vector<int> nodes, double heartbeat_timeout_s = 0.35);

  // UNRELIABLE when `limit` or more frames of a node were rejected within `window_s` (default
  // 10 in 1 s: a board sends 210 frames/s, so 5% of a second's traffic).
  void set_link_policy(unsigned limit, double window_s);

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
  // The rejoin of a restarted board through the enable sequence (see the policy above).
  void set_rejoin(bool on) { rejoin_ = on; }
  // A command of the enable sequence is resent when the board's state has not followed it
  // within this time: ten telemetry periods (TELEM_B carries the state every 5 ms), so a lost
  // MODE frame delays the rejoin by 50 ms, and a board is never sent two in one heartbeat.
  static constexpr double rejoin_retry_s = 0.05;
  // true from a board's loss until its arm has rejoined
  bool lost(int node) const { return lost_.at(node); }

  // Drains the bus, updates telemetry and health at sim time t.
  void poll(double t);

  const JointTelemetry& telemetry(int node) const { return tel_.at(node); }
  const BoardHealth& health(int node) const { return health_.at(node); }
  // node 1..4 (any node: frames of a node not on this bus are counted as its `unknown`)
  const LinkStats& link(int node) const { return link_.at(node); }
  // frames with an ID outside the protocol (neither board-to-master nor master-to-board)
  uint64_t foreign_frames() const { return foreign_; }
  bool arm_usable(int group) const;
  std::vector<MasterEvent> take_events();
  uint64_t frames_sent() const { return sent_; }
  uint64_t frames_received() const { return received_; }
  uint64_t decode_errors() const { return decode_errors_; }  // garbled frames, all nodes

 private:
  void send(const wb_can_frame& f);
  void mode(int node, int cmd);
  void log(const std::string& what);
  static int group_of(int node) { return node <= 2 ? 0 : 1; }
  bool on_bus(int node) const;
  wb_reject check_sequence(int node, int type, const wb_frame_desc& d, const int32_t* raw);
  void rejected(int node, wb_reject why, double t);
  void update_link_health(int node, double t);
  void track_enabled(int node);
  void rejoin_arm(int group, double t);
  void mode_to_nodes(int node, int cmd);

  wb_bus* bus_;
  std::vector<int> nodes_;
  double hb_timeout_;
  double now_ = 0;
  bool feed_ = true;
  std::array<uint8_t, 5> ctr_mode_{}, ctr_sp_{};
  std::array<uint8_t, 2> ctr_alpha_{};
  std::array<JointTelemetry, 5> tel_{};
  std::array<BoardHealth, 5> health_{};
  std::array<LinkStats, 5> link_{};
  struct Seq {
    uint8_t last = 0;
    bool valid = false;
  };
  std::array<std::array<Seq, 3>, 5> seq_{};        // per node, per TELEM_A / TELEM_B / HEARTBEAT
  std::array<std::vector<double>, 5> reject_t_{};  // times of the rejections in the window
  unsigned link_limit_ = 10;
  double link_window_ = 1.0;
  uint64_t foreign_ = 0;
  std::array<bool, 2> arm_ok_{{true, true}};
  // the enable sequence's view of each node: the state its newest TELEM_B or HEARTBEAT
  // reported, whether this master commanded it on (ENABLE, no DISABLE or CLEAR_FAULT since)
  // and it then reported ENABLED, whether it is lost, and when the sequence last commanded it
  std::array<int, 5> live_state_{{-1, -1, -1, -1, -1}};
  std::array<bool, 5> commanded_on_{}, seen_enabled_{}, lost_{};
  std::array<double, 5> rejoin_cmd_t_{{-1, -1, -1, -1, -1}};
  std::array<int, 5> rejoin_cmd_state_{{-1, -1, -1, -1, -1}};  // the state it was commanded in
  bool rejoin_ = false;
  std::vector<MasterEvent> events_;
  uint64_t sent_ = 0, received_ = 0, decode_errors_ = 0;
};

}  // namespace wb
