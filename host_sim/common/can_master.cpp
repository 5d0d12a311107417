#include "can_master.hpp"

#include <algorithm>
#include <stdexcept>

#include "can_codec.hpp"

namespace wb {

CanMaster::CanMaster(wb_bus* bus, std::vector<int> nodes, double heartbeat_timeout_s)
    : bus_(bus), nodes_(std::move(nodes)), hb_timeout_(heartbeat_timeout_s) {
  for (int n : nodes_) {
    if (n < 1 || n > 4) throw std::invalid_argument("CanMaster: node " + std::to_string(n));
  }
}

void CanMaster::log(const std::string& what) { events_.push_back({now_, what}); }

std::vector<MasterEvent> CanMaster::take_events() {
  std::vector<MasterEvent> e;
  e.swap(events_);
  return e;
}

void CanMaster::send(const wb_can_frame& f) {
  if (wb_bus_send(bus_, &f) < 0) {
    log("send failed for ID " + std::to_string(f.id));
    return;
  }
  ++sent_;
}

void CanMaster::mode(int node, int cmd) {
  const wb_frame_type& t = frame_type("MODE");
  std::array<double, WB_MAX_SIGS> v{};
  ctr_mode_[node] = static_cast<uint8_t>((ctr_mode_[node] + 1) & 15);
  v[WB_MODE_MODE_CMD] = cmd;
  v[WB_MODE_MODE_COUNTER] = ctr_mode_[node];
  send(encode(t, static_cast<unsigned>(node), v));
  mode_to_nodes(node, cmd);
}

// What a MODE command means for the enable sequence's view of the node(s) it went to.
void CanMaster::mode_to_nodes(int node, int cmd) {
  for (int n = 1; n <= 4; ++n) {
    if (node != 0 && node != n) continue;
    if (cmd == 1) {
      commanded_on_[n] = true;  // ENABLE: from now on, DISABLED or BOOT means it restarted
    } else if (cmd == 0 || (cmd == 3 && live_state_[n] != static_cast<int>(BoardState::Enabled))) {
      // DISABLE, or CLEAR_FAULT of a SAFE or FAULT board: DISABLED is what we asked for
      commanded_on_[n] = false;
      seen_enabled_[n] = false;
    }
  }
}

void CanMaster::enable(int node) { mode(node, 1); }
void CanMaster::disable(int node) { mode(node, 0); }
void CanMaster::hold(int node) { mode(node, 2); }
void CanMaster::clear_fault(int node) { mode(node, 3); }

bool CanMaster::arm_usable(int group) const { return arm_ok_.at(group); }

bool CanMaster::send_setpoint(int node, const JointSetpoint& sp) {
  const wb_frame_type& t = frame_type("SETPOINT");
  std::array<double, WB_MAX_SIGS> v{};
  v[WB_SETPOINT_SP_Q_D] = sp.q_d;
  v[WB_SETPOINT_SP_K_QI] = sp.k_qi;
  v[WB_SETPOINT_SP_C] = sp.c;
  v[WB_SETPOINT_SP_TAU_CAP] = sp.tau_cap;
  // encode first: a NaN throws before anything (counter included) changes
  v[WB_SETPOINT_SP_COUNTER] = (ctr_sp_.at(node) + 1) & 15;
  wb_can_frame f = encode(t, static_cast<unsigned>(node), v);
  if (!feed_ || !arm_ok_[group_of(node)]) return false;
  ctr_sp_[node] = static_cast<uint8_t>(v[WB_SETPOINT_SP_COUNTER]);
  send(f);
  return true;
}

bool CanMaster::send_alpha(int group, double alpha) {
  const wb_frame_type& t = frame_type("ALPHA");
  std::array<double, WB_MAX_SIGS> v{};
  v[WB_ALPHA_AL_ALPHA] = alpha;
  v[WB_ALPHA_AL_COUNTER] = (ctr_alpha_.at(group) + 1) & 15;
  wb_can_frame f = encode(t, static_cast<unsigned>(group), v);
  if (!feed_ || !arm_ok_[group]) return false;
  ctr_alpha_[group] = static_cast<uint8_t>(v[WB_ALPHA_AL_COUNTER]);
  send(f);
  return true;
}

void CanMaster::set_link_policy(unsigned limit, double window_s) {
  if (limit < 1 || !(window_s > 0)) {
    throw std::invalid_argument("CanMaster::set_link_policy: limit must be >= 1 and window_s > 0");
  }
  link_limit_ = limit;
  link_window_ = window_s;
}

bool CanMaster::on_bus(int node) const {
  return std::find(nodes_.begin(), nodes_.end(), node) != nodes_.end();
}

// The board's rule (firmware/app/wb_board.c seq_check): an advance of 1..3 is accepted (up to
// two lost frames), 0 is a repeat, anything else is stale and becomes the reference, so that the
// board's next frame re-synchronizes. The first frame is the reference.
wb_reject CanMaster::check_sequence(int node, int type, const wb_frame_desc& d, const int32_t* raw) {
  if (d.counter_sig < 0) return WB_OK;
  Seq& s = seq_[node][type];
  const uint8_t ctr = static_cast<uint8_t>(raw[d.counter_sig]);
  if (!s.valid) {
    s = {ctr, true};
    return WB_OK;
  }
  const uint8_t delta = static_cast<uint8_t>((ctr - s.last) & 15);
  if (delta == 0) return WB_REJ_REPEATED;
  s.last = ctr;
  return delta <= 3 ? WB_OK : WB_REJ_STALE;
}

void CanMaster::rejected(int node, wb_reject why, double t) {
  LinkStats& l = link_[node];
  switch (why) {
    case WB_REJ_LENGTH: ++l.length; break;
    case WB_REJ_CRC: ++l.crc; break;
    case WB_REJ_REPEATED: ++l.repeated; break;
    case WB_REJ_STALE: ++l.stale; break;
    case WB_REJ_NODE: ++l.unknown; break;
    default: ++l.range; break;
  }
  if (why == WB_REJ_LENGTH || why == WB_REJ_CRC || why == WB_REJ_RANGE) ++decode_errors_;
  reject_t_[node].push_back(t);
}

void CanMaster::update_link_health(int node, double t) {
  std::vector<double>& r = reject_t_[node];
  r.erase(r.begin(), std::find_if(r.begin(), r.end(),
                                  [&](double x) { return t - x < link_window_; }));
  BoardHealth& h = health_[node];
  const bool bad = r.size() >= link_limit_;
  if (bad != h.unreliable) {
    const LinkStats& l = link_[node];
    log("node " + std::to_string(node) +
        (bad ? " unreliable: " + std::to_string(r.size()) + " frames rejected in " +
                   std::to_string(link_window_) + " s (so far: garbled " +
                   std::to_string(l.garbled()) + ", crc " + std::to_string(l.crc) +
                   ", repeated " + std::to_string(l.repeated) + ", stale " +
                   std::to_string(l.stale) + ")"
             : " link reliable again"));
    h.unreliable = bad;
  }
}

void CanMaster::poll(double t) {
  now_ = t;
  wb_can_frame f;
  for (int i = 0; i < 100000 && wb_bus_recv(bus_, &f, 0) == 1; ++i) {
    unsigned n = 0;
    const wb_frame_type* ft = frame_type_of(f.id, &n);
    if (!ft) {
      ++foreign_;  // no frame of the protocol has this ID
      continue;
    }
    const std::string name = ft->name;
    const int type = name == "TELEM_A" ? 0 : name == "TELEM_B" ? 1 : name == "HEARTBEAT" ? 2 : -1;
    if (type < 0 || n < 1 || n > 4) continue;  // master-to-board (our own) or plant frames
    const int node = static_cast<int>(n);
    if (!on_bus(node)) {
      rejected(node, WB_REJ_NODE, t);
      continue;
    }
    Decoded d = decode(*ft, f);
    wb_reject why = d.status;
    if (why == WB_OK) why = check_sequence(node, type, *ft->desc, d.raw.data());
    if (why != WB_OK) {
      rejected(node, why, t);
      continue;
    }
    ++received_;
    JointTelemetry& tl = tel_[n];
    LinkStats& l = link_[n];
    if (type == 0) {
      ++l.telem_a;
      tl.t = t;
      tl.q = d.value[WB_TELEM_A_TA_Q];
      tl.th_m = d.value[WB_TELEM_A_TA_TH_M];
      tl.q_dot = d.value[WB_TELEM_A_TA_Q_DOT];
      tl.tau_s = d.value[WB_TELEM_A_TA_TAU_S];
      ++tl.count;
    } else if (type == 1) {
      ++l.telem_b;
      tl.k_q = d.value[WB_TELEM_B_TB_K_Q];
      tl.k_qi = d.value[WB_TELEM_B_TB_K_QI];
      tl.tau_m = d.value[WB_TELEM_B_TB_TAU_M];
      tl.state = d.raw[WB_TELEM_B_TB_STATE];
      tl.limits = d.raw[WB_TELEM_B_TB_LIMITS];
      live_state_[n] = tl.state;
    } else {
      ++l.heartbeats;
      BoardHealth& h = health_[n];
      h.last_heartbeat = t;
      h.state = d.raw[WB_HEARTBEAT_HB_STATE];
      live_state_[n] = h.state;
      h.faults = d.raw[WB_HEARTBEAT_HB_FAULTS];
      if (d.raw[WB_HEARTBEAT_HB_REJECTED] > h.rejected && h.proto_hash >= 0) {
        log("node " + std::to_string(n) + " rejected " +
            std::to_string(d.raw[WB_HEARTBEAT_HB_REJECTED] - h.rejected) + " frame(s), last reason " +
            std::to_string(d.raw[WB_HEARTBEAT_HB_LAST_REJECT]));
      } else if (d.raw[WB_HEARTBEAT_HB_REJECTED] < h.rejected) {
        // its count went back: a restarted board counts from 0 (not a negative rejection)
        log("node " + std::to_string(n) + " counts its rejections from " +
            std::to_string(d.raw[WB_HEARTBEAT_HB_REJECTED]) + " again (it restarted)");
      }
      h.rejected = d.raw[WB_HEARTBEAT_HB_REJECTED];
      h.last_reject = d.raw[WB_HEARTBEAT_HB_LAST_REJECT];
      if (h.proto_hash < 0 && d.raw[WB_HEARTBEAT_HB_PROTO_HASH] != static_cast<int>(WB_PROTO_HASH)) {
        log("node " + std::to_string(n) + " speaks another protocol (hash " +
            std::to_string(d.raw[WB_HEARTBEAT_HB_PROTO_HASH]) + ")");
      }
      h.proto_hash = d.raw[WB_HEARTBEAT_HB_PROTO_HASH];
    }
  }
  // health, per node
  for (int n : nodes_) {
    BoardHealth& h = health_[n];
    bool missing = h.last_heartbeat < 0 ? t > hb_timeout_ : t - h.last_heartbeat > hb_timeout_;
    if (missing != h.missing) {
      if (missing || h.last_heartbeat >= 0) {
        log("node " + std::to_string(n) + (missing ? " missing (no heartbeat)" : " back"));
      }
      h.missing = missing;
    }
    update_link_health(n, t);
    track_enabled(n);
  }
  for (int g = 0; g < 2; ++g) rejoin_arm(g, t);
  // health, per arm
  std::array<bool, 2> ok{{true, true}};
  for (int n : nodes_) {
    const BoardHealth& h = health_[n];
    // the newest state the board reported (TELEM_B every 5 ms, heartbeat every 100 ms): after
    // the enable sequence the arm must be fed at once, before the board's watchdog expires
    const int st = live_state_[n];
    bool bad = h.missing || st == static_cast<int>(BoardState::Fault) ||
               st == static_cast<int>(BoardState::Safe) || h.proto_hash != static_cast<int>(WB_PROTO_HASH);
    if (h.last_heartbeat < 0 && t <= hb_timeout_) bad = false;  // still coming up
    if (bad || h.unreliable || lost_[n]) ok[group_of(n)] = false;
  }
  for (int g = 0; g < 2; ++g) {
    if (ok[g] != arm_ok_[g]) {
      log(std::string(g == 0 ? "right" : "left") + " arm " +
          (ok[g] ? "usable again" : "not usable: setpoints stopped"));
      arm_ok_[g] = ok[g];
    }
  }
}

// A node this master enabled, that reported ENABLED, and now reports BOOT or DISABLED (which
// no command of ours asked for: see mode_to_nodes) has lost its state: it restarted. A node
// only missing is not lost: it may come back as it was (a link that dropped frames, its state
// and latches intact), and the missing rule keeps its arm out meanwhile.
void CanMaster::track_enabled(int n) {
  const int st = live_state_[n];
  if (commanded_on_[n] && st == static_cast<int>(BoardState::Enabled) && !health_[n].missing)
    seen_enabled_[n] = true;
  if (lost_[n] && !rejoin_ && commanded_on_[n] && st == static_cast<int>(BoardState::Enabled)) {
    // without the rejoin policy, an operator's explicit ENABLE brings the node back
    lost_[n] = false;
    log("node " + std::to_string(n) + " ENABLED again (an explicit ENABLE)");
  }
  if (!seen_enabled_[n] || lost_[n]) return;
  const bool rebooted = st == static_cast<int>(BoardState::Boot) ||
                        st == static_cast<int>(BoardState::Disabled);
  if (!rebooted) return;
  lost_[n] = true;
  rejoin_cmd_t_[n] = -1;
  log("node " + std::to_string(n) + " lost (it reports " +
      std::string(st == static_cast<int>(BoardState::Boot) ? "BOOT" : "DISABLED") +
      ": it restarted): its arm is out " +
      (rejoin_ ? "until it rejoins through the enable sequence" : "(rejoin off)"));
}

// The enable sequence for an arm with a lost board (the policy in can_master.hpp).
void CanMaster::rejoin_arm(int g, double t) {
  std::vector<int> arm;
  for (int n : nodes_)
    if (group_of(n) == g) arm.push_back(n);
  const bool any_lost = std::any_of(arm.begin(), arm.end(), [&](int n) { return lost_[n]; });
  if (!rejoin_ || !any_lost) return;
  for (int n : arm) {  // every board of the arm present, reliable, on this protocol, no FAULT
    const BoardHealth& h = health_[n];
    const int st = live_state_[n];
    if (h.missing || h.unreliable || h.proto_hash != static_cast<int>(WB_PROTO_HASH) || st < 0 ||
        st == static_cast<int>(BoardState::Boot) || st == static_cast<int>(BoardState::Fault))
      return;
  }
  bool all_on = true;
  for (int n : arm) {
    const int st = live_state_[n];
    if (st == static_cast<int>(BoardState::Enabled)) continue;
    all_on = false;
    // the next step at once; the same step again only after rejoin_retry_s
    if (rejoin_cmd_t_[n] >= 0 && rejoin_cmd_state_[n] == st && t - rejoin_cmd_t_[n] < rejoin_retry_s)
      continue;
    rejoin_cmd_t_[n] = t;
    rejoin_cmd_state_[n] = st;
    if (st == static_cast<int>(BoardState::Safe)) {
      log("rejoin: CLEAR_FAULT to node " + std::to_string(n) + " (SAFE)");
      clear_fault(n);
    } else {
      log("rejoin: ENABLE to node " + std::to_string(n) + " (DISABLED)");
      enable(n);
    }
  }
  if (!all_on) return;
  std::string which;
  for (int n : arm) {
    which += (which.empty() ? "" : ", ") + std::to_string(n);
    lost_[n] = false;
    rejoin_cmd_t_[n] = -1;
  }
  log(std::string(g == 0 ? "right" : "left") + " arm rejoined: nodes " + which +
      " ENABLED again through the enable sequence");
}

}  // namespace wb
