// test_can_master.cpp - the host CAN master against four boards in-process (the same board code
// and frames as on the robot): enable, setpoints and alpha arriving, NaN refused, saturation,
// the health policy when a board goes missing, and the rejection of bad board-to-master frames
// (counted per node and reason) with the policy that stops an arm on a flood of them, and a
// restarted board's rejoin, only through the enable sequence (or not at all with rejoin off).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "can_master.hpp"

extern "C" {
#include "wb_board_io.h"
#include "wb_can_gen.h"
#include "wb_inproc_bus.h"
}

namespace {

// Four boards on in-process buses, a plant that holds every link still (encoders at zero).
class Rig : public ::testing::Test {
 protected:
  void SetUp() override {
    wb_inproc_init(&robot_);
    wb_inproc_init(&plant_);
    for (int i = 0; i < 4; ++i) {
      wb_board_config cfg;
      wb_board_default_config(&cfg, static_cast<uint8_t>(i + 1));
      wb_board_init(&boards_[i], &cfg);
      rb_[i] = wb_inproc_open(&robot_, 0);
      pb_[i] = wb_inproc_open(&plant_, 0);
      uint32_t ids[4];
      unsigned n = wb_board_rx_ids(&cfg, ids, 4);
      for (unsigned k = 0; k < n; ++k) wb_inproc_add_filter(rb_[i], ids[k], 0x7FF);
      wb_inproc_add_filter(pb_[i], WB_SENSOR_ID_BASE + static_cast<uint32_t>(i + 1), 0x7FF);
    }
    sim_ = wb_inproc_open(&plant_, 0);
    master_ = std::make_unique<wb::CanMaster>(wb_inproc_open(&robot_, 0),
                                              std::vector<int>{1, 2, 3, 4});
    spoof_ = wb_inproc_open(&robot_, 0);
  }

  // A frame of type fd from `spoof_` (what a faulty or hostile node would put on the bus).
  void inject(const wb_frame_desc& fd, uint32_t id, std::array<int32_t, WB_MAX_SIGS> raw,
              int dlc = -1) {
    wb_can_frame f;
    wb_encode(&fd, id, raw.data(), &f);
    if (dlc >= 0) f.dlc = static_cast<uint8_t>(dlc);
    ASSERT_EQ(wb_bus_send(spoof_, &f), 0);
  }
  // The same with one signal's raw bits written past the encoder (which saturates).
  void inject_raw(const wb_frame_desc& fd, uint32_t id, unsigned sig, int32_t raw_value) {
    wb_can_frame f;
    std::array<int32_t, WB_MAX_SIGS> raw{};
    wb_encode(&fd, id, raw.data(), &f);
    wb_put_raw(f.data, &fd.sigs[sig], raw_value);
    if (fd.crc_sig >= 0) f.data[fd.dlc - 1] = wb_crc8(id, f.data, static_cast<uint8_t>(fd.dlc - 1));
    ASSERT_EQ(wb_bus_send(spoof_, &f), 0);
  }

  // One 1 ms tick: sensor frames out, boards run (except the silenced one), master polls.
  void tick(int silent_node = 0) {
    for (int n = 1; n <= 4; ++n) {
      int32_t raw[WB_SENSOR_NSIG] = {0, 0, static_cast<int32_t>(t_ & 255)};
      wb_can_frame f;
      wb_encode(&wb_sensor_desc, WB_SENSOR_ID_BASE + static_cast<uint32_t>(n), raw, &f);
      wb_bus_send(sim_, &f);
    }
    for (int i = 0; i < 4; ++i) {
      if (i + 1 != silent_node) wb_board_service(&boards_[i], rb_[i], pb_[i]);
    }
    wb_can_frame a;
    while (wb_bus_recv(sim_, &a, 0) == 1) {
    }
    ++t_;
    master_->poll(t_ * 1e-3);
  }
  void run(int ticks, int silent_node = 0) {
    for (int i = 0; i < ticks; ++i) tick(silent_node);
  }
  // A power cycle of a board: what was sent to it while it was off is gone, and it boots as
  // a fresh board (BOOT, then DISABLED on its first tick).
  void restart(int node) {
    wb_can_frame f;
    while (wb_bus_recv(rb_[node - 1], &f, 0) == 1) {
    }
    while (wb_bus_recv(pb_[node - 1], &f, 0) == 1) {
    }
    wb_board_config cfg = boards_[node - 1].cfg;
    wb_board_init(&boards_[node - 1], &cfg);
  }
  // Enabled and fed with setpoints on all four boards for `ticks` ms.
  void enable_and_feed(const wb::JointSetpoint& sp, int ticks) {
    run(10);
    master_->enable();
    for (int k = 0; k < ticks / 10; ++k) {
      for (int n = 1; n <= 4; ++n) master_->send_setpoint(n, sp);
      run(10);
    }
  }
  // The planner's side: setpoints every 10 ms to every usable arm (send_setpoint skips the
  // others); returns the time of the first event `what`, or -1.
  double feed_until(const wb::JointSetpoint& sp, int ticks, const std::string& what,
                    int silent_node = 0) {
    double at = -1;
    for (int k = 0; k < ticks; ++k) {
      if (k % 10 == 0)
        for (int n = 1; n <= 4; ++n) master_->send_setpoint(n, sp);
      tick(silent_node);
      for (const auto& e : master_->take_events()) {
        events_.push_back(e.what);
        if (at < 0 && e.what == what) at = e.t;
      }
    }
    return at;
  }
  bool logged(const std::string& what) const {
    return std::find(events_.begin(), events_.end(), what) != events_.end();
  }
  std::vector<std::string> events_;

  wb_inproc_bus robot_{}, plant_{};
  wb_board boards_[4];
  wb_bus *rb_[4], *pb_[4], *sim_, *spoof_ = nullptr;
  std::unique_ptr<wb::CanMaster> master_;
  uint32_t t_ = 0;
};

TEST_F(Rig, EnablesBoardsAndDeliversSetpointsAndAlpha) {
  run(10);
  master_->enable();
  wb::JointSetpoint sp;
  sp.q_d = 0.25;
  sp.k_qi = 120;
  for (int k = 0; k < 20; ++k) {  // 200 ms of 100 Hz setpoints
    for (int n = 1; n <= 4; ++n) EXPECT_TRUE(master_->send_setpoint(n, sp));
    run(10);
  }
  for (int n = 1; n <= 4; ++n) {
    const auto& tl = master_->telemetry(n);
    EXPECT_EQ(tl.state, static_cast<int>(wb::BoardState::Enabled)) << "node " << n;
    EXPECT_NEAR(tl.k_q, 60.0, 1.0 / 128) << "node " << n;  // eq. 17: 120 in series with 120
    EXPECT_NEAR(tl.k_qi, 120.0, 1.0 / 16) << "node " << n;
    EXPECT_EQ(boards_[n - 1].rejected, 0u);
  }
  // elbow limits are -2.36..0: a posture of 0.25 was clamped by the core there
  EXPECT_NEAR(boards_[0].sp.q_d, 0.25, 1.0 / 4096);
  for (int k = 0; k < 10; ++k) {  // 100 ms: alpha at 200 Hz to the left arm, setpoints to all
    for (int n = 1; n <= 4; ++n) master_->send_setpoint(n, sp);
    ASSERT_TRUE(master_->send_alpha(1, 0.5));
    run(5);
    ASSERT_TRUE(master_->send_alpha(1, 0.5));
    run(5);
  }
  // eq. 24 on the board: series stiffness alpha * 60, reached after the rate limit
  EXPECT_NEAR(master_->telemetry(3).k_q, 30.0, 1.0 / 128);
  EXPECT_NEAR(master_->telemetry(3).k_qi, 40.0, 1.0 / 16);  // (0.25 / 0.75) 120
  EXPECT_NEAR(master_->telemetry(1).k_q, 60.0, 1.0 / 128);  // the other arm is unchanged
  EXPECT_EQ(master_->health(3).proto_hash, static_cast<int>(WB_PROTO_HASH));
}

TEST_F(Rig, RefusesNanNamingTheFieldAndKeepsTheSequence) {
  run(10);
  master_->enable();
  wb::JointSetpoint sp;
  sp.k_qi = 50;
  sp.q_d = std::nan("");
  try {
    master_->send_setpoint(1, sp);
    FAIL() << "NaN was encoded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("SETPOINT.SP_Q_D"), std::string::npos) << e.what();
  }
  sp.q_d = -0.4;
  EXPECT_TRUE(master_->send_setpoint(1, sp));
  run(2);
  EXPECT_EQ(boards_[0].rejected, 0u);  // the refused frame did not consume a counter value
  EXPECT_NEAR(boards_[0].sp.q_d, -0.4, 1.0 / 4096);
}

TEST_F(Rig, SaturatesOutOfRangeValuesInsteadOfWrapping) {
  run(10);
  master_->enable();
  wb::JointSetpoint sp;
  sp.q_d = 100.0;  // DBC range is +-3.5 rad
  sp.k_qi = 1e9;   // DBC range 0..1000
  sp.c = -1;       // DBC range 0..0.12
  EXPECT_TRUE(master_->send_setpoint(1, sp));
  run(2);
  EXPECT_EQ(boards_[0].rejected, 0u);
  EXPECT_NEAR(boards_[0].sp.q_d, 3.5, 1.0 / 4096);
  EXPECT_NEAR(boards_[0].sp.k_qi, 1000.0, 1.0 / 32);
  EXPECT_NEAR(boards_[0].sp.c, 0.0, 0.0);
}

TEST_F(Rig, MissingBoardStopsItsArmOnly) {
  run(10);
  master_->enable();
  wb::JointSetpoint sp;
  sp.k_qi = 60;
  for (int k = 0; k < 50; ++k) {  // 0.5 s healthy
    for (int n = 1; n <= 4; ++n) master_->send_setpoint(n, sp);
    run(10);
  }
  EXPECT_TRUE(master_->arm_usable(0));
  (void)master_->take_events();
  for (int k = 0; k < 60; ++k) {  // node 2 stops answering for 0.6 s
    for (int n = 1; n <= 4; ++n) master_->send_setpoint(n, sp);
    run(10, /*silent_node=*/2);
  }
  EXPECT_TRUE(master_->health(2).missing);
  EXPECT_FALSE(master_->arm_usable(0));
  EXPECT_TRUE(master_->arm_usable(1));
  EXPECT_FALSE(master_->send_setpoint(1, sp));  // the right arm gets no more setpoints ...
  EXPECT_TRUE(master_->send_setpoint(3, sp));   // ... the left one does
  bool logged_missing = false, logged_arm = false;
  for (const auto& e : master_->take_events()) {
    logged_missing |= e.what == "node 2 missing (no heartbeat)";
    logged_arm |= e.what == "right arm not usable: setpoints stopped";
  }
  EXPECT_TRUE(logged_missing);
  EXPECT_TRUE(logged_arm);
  // node 1 is no longer fed: its watchdog takes it to SAFE, and the master sees that; the left
  // arm, still fed, stays enabled
  for (int k = 0; k < 20; ++k) {
    master_->send_setpoint(3, sp);
    master_->send_setpoint(4, sp);
    run(10, 2);
  }
  EXPECT_EQ(master_->health(1).state, static_cast<int>(wb::BoardState::Safe));
  EXPECT_EQ(master_->health(3).state, static_cast<int>(wb::BoardState::Enabled));
}

TEST_F(Rig, RejectsAndCountsBadBoardFramesPerNode) {
  run(100);  // 20 telemetry pairs and one heartbeat per board
  const wb::LinkStats& l1 = master_->link(1);
  EXPECT_EQ(l1.telem_a, 20u);
  EXPECT_EQ(l1.telem_b, 20u);
  EXPECT_EQ(l1.heartbeats, 1u);
  EXPECT_EQ(l1.rejected(), 0u);
  const uint64_t received = master_->frames_received();
  const double q_before = master_->telemetry(1).q;
  // wrong length; a field outside its DBC range (TA_Q raw -8192 < -3.999 rad; CRC right);
  // a bit flipped after the CRC was computed
  const int32_t last = (boards_[0].telem_counter + 15) & 15;  // the pair's last counter
  inject(wb_telem_a_desc, WB_TELEM_A_ID_BASE + 1, {100, 0, 0, 0, (last + 1) & 15}, 7);
  inject_raw(wb_telem_a_desc, WB_TELEM_A_ID_BASE + 1, WB_TELEM_A_TA_Q, -8192);
  {
    wb_can_frame f;
    const int32_t raw[WB_MAX_SIGS] = {100, 0, 0, 0, (last + 1) & 15};
    wb_encode(&wb_telem_a_desc, WB_TELEM_A_ID_BASE + 1, raw, &f);
    f.data[2] ^= 0x10;
    ASSERT_EQ(wb_bus_send(spoof_, &f), 0);
  }
  // TELEM_B (CRC right) repeating the counter the board sent last, then one 8 ahead of it
  std::array<int32_t, WB_MAX_SIGS> tb{};
  tb[WB_TELEM_B_TB_STATE] = 4;  // a spoofed FAULT: must not reach the master's view
  tb[WB_TELEM_B_TB_COUNTER] = last;
  inject(wb_telem_b_desc, WB_TELEM_B_ID_BASE + 1, tb);
  tb[WB_TELEM_B_TB_COUNTER] = (last + 8) & 15;
  inject(wb_telem_b_desc, WB_TELEM_B_ID_BASE + 1, tb);
  // an ID outside the protocol
  inject(wb_telem_a_desc, WB_TELEM_A_ID_BASE + 9, {0, 0, 0, 0});
  master_->poll(t_ * 1e-3);
  EXPECT_EQ(l1.length, 1u);
  EXPECT_EQ(l1.range, 1u);
  EXPECT_EQ(l1.repeated, 1u);
  EXPECT_EQ(l1.stale, 1u);
  EXPECT_EQ(l1.crc, 1u);
  EXPECT_EQ(master_->decode_errors(), 3u);
  EXPECT_EQ(master_->foreign_frames(), 1u);
  EXPECT_EQ(master_->frames_received(), received);  // none of them accepted
  EXPECT_EQ(master_->telemetry(1).q, q_before);
  EXPECT_NE(master_->telemetry(1).state, 4);
  for (int n = 2; n <= 4; ++n) EXPECT_EQ(master_->link(n).rejected(), 0u) << "node " << n;
  // the stale frame became the reference: the board's next TELEM_B is stale too, the one after
  // is in sequence again; accepted counts are exactly what the board sent
  run(10);
  EXPECT_EQ(l1.stale, 2u);
  EXPECT_EQ(l1.telem_a, 22u);
  EXPECT_EQ(l1.telem_b, 21u);
  EXPECT_FALSE(master_->health(1).unreliable);  // 6 rejections: under the limit of 10
  EXPECT_TRUE(master_->arm_usable(0));
}

TEST_F(Rig, FramesOfANodeNotOnTheBusAreUnknown) {
  wb::CanMaster right(wb_inproc_open(&robot_, 0), std::vector<int>{1, 2});
  run(100);
  right.poll(t_ * 1e-3);
  EXPECT_EQ(right.link(1).telem_a, 20u);
  EXPECT_EQ(right.link(3).unknown, 41u);  // 20 + 20 telemetry frames and one heartbeat
  EXPECT_EQ(right.link(3).telem_a, 0u);
  EXPECT_EQ(right.telemetry(3).count, 0u);
}

TEST_F(Rig, FloodOfBadFramesStopsTheArmUntilItEnds) {
  run(100);
  EXPECT_TRUE(master_->arm_usable(0));
  (void)master_->take_events();
  for (int i = 0; i < 12; ++i) {  // 12 garbled frames "from node 2" in one tick
    inject(wb_heartbeat_desc, WB_HEARTBEAT_ID_BASE + 2, {}, 3);
  }
  run(1);
  EXPECT_EQ(master_->link(2).length, 12u);
  EXPECT_TRUE(master_->health(2).unreliable);
  EXPECT_FALSE(master_->arm_usable(0));
  EXPECT_TRUE(master_->arm_usable(1));
  wb::JointSetpoint sp;
  EXPECT_FALSE(master_->send_setpoint(1, sp));
  bool logged = false;
  for (const auto& e : master_->take_events()) {
    logged |= e.what.rfind("node 2 unreliable: 12 frames rejected in 1", 0) == 0;
  }
  EXPECT_TRUE(logged);
  // still inside the window: still unusable; a whole clean window later: usable again
  run(990);
  EXPECT_FALSE(master_->arm_usable(0));
  run(20);
  EXPECT_FALSE(master_->health(2).unreliable);
  EXPECT_TRUE(master_->arm_usable(0));
  bool back = false;
  for (const auto& e : master_->take_events()) back |= e.what == "node 2 link reliable again";
  EXPECT_TRUE(back);
}

TEST_F(Rig, LinkPolicyIsConfigurableAndChecked) {
  EXPECT_THROW(master_->set_link_policy(0, 1.0), std::invalid_argument);
  EXPECT_THROW(master_->set_link_policy(5, 0.0), std::invalid_argument);
  master_->set_link_policy(1, 0.5);
  run(10);
  inject(wb_telem_a_desc, WB_TELEM_A_ID_BASE + 4, {0, 0, 0, 0}, 2);
  run(1);
  EXPECT_TRUE(master_->health(4).unreliable);
  EXPECT_FALSE(master_->arm_usable(1));
  EXPECT_TRUE(master_->arm_usable(0));
}

// Issue #12's flood: random frames under the boards' own telemetry and heartbeat IDs, 40 per
// 1 ms tick (about the bus's capacity beside the real traffic). Without counter and CRC the master
// counted them all as telemetry; now a spoof passes only with CRC-8 and counter both right
// (random: 1/256 x 3/16, about 1 in 1365), and every node is UNRELIABLE while it lasts, so its
// arm gets no setpoints whatever slips through.
TEST_F(Rig, SpoofedFloodIsRejectedAndCounted) {
  run(10);
  const uint32_t ids[12] = {0x101, 0x102, 0x103, 0x104, 0x111, 0x112,
                            0x113, 0x114, 0x701, 0x702, 0x703, 0x704};
  uint64_t x = 12345;  // deterministic: the same frames every run
  auto next = [&x]() {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<uint32_t>(x >> 33);
  };
  uint64_t spoofed = 0;
  for (int k = 0; k < 200; ++k) {
    for (int i = 0; i < 40; ++i) {
      wb_can_frame f{};
      f.id = ids[next() % 12];
      f.dlc = 8;
      for (auto& b : f.data) b = static_cast<uint8_t>(next());
      ASSERT_EQ(wb_bus_send(spoof_, &f), 0);
      ++spoofed;
    }
    run(1);
    if (k == 100) {
      for (int n = 1; n <= 4; ++n) EXPECT_TRUE(master_->health(n).unreliable) << "node " << n;
      EXPECT_FALSE(master_->arm_usable(0));
      EXPECT_FALSE(master_->arm_usable(1));
    }
  }
  uint64_t rejected = 0, crc = 0, excess = 0;
  for (int n = 1; n <= 4; ++n) {
    const wb::LinkStats& l = master_->link(n);
    rejected += l.rejected();
    crc += l.crc;
    // what board n sent in the 210 ticks: a telemetry pair every 5 ticks, a heartbeat every 100
    const uint64_t pairs = boards_[n - 1].tick / 5, hbs = boards_[n - 1].tick / 100;
    auto over = [](uint64_t got, uint64_t sent) { return got > sent ? got - sent : 0; };
    excess += over(l.telem_a, pairs) + over(l.telem_b, pairs) + over(l.heartbeats, hbs);
    EXPECT_GE(l.telem_a + 3, pairs) << "node " << n;  // genuine frames still get through
  }
  // nearly every spoof fails the CRC (255/256); the counter stops most of the rest
  EXPECT_GE(crc, spoofed * 99 / 100);
  EXPECT_GE(rejected, spoofed - excess);
  // accepted beyond what the boards sent: about spoofed / 1365 = 6 expected, bounded here at
  // 0.2% (the old master: all 8000)
  EXPECT_LE(excess, spoofed / 500);
  std::printf("spoofed %llu: rejected %llu (crc %llu), accepted beyond what was sent %llu\n",
              static_cast<unsigned long long>(spoofed), static_cast<unsigned long long>(rejected),
              static_cast<unsigned long long>(crc), static_cast<unsigned long long>(excess));
}

TEST_F(Rig, RestartedBoardRejoinsOnlyThroughTheEnableSequence) {
  master_->set_rejoin(true);
  wb::JointSetpoint sp;
  sp.k_qi = 60;
  enable_and_feed(sp, 300);
  ASSERT_TRUE(master_->arm_usable(0));
  (void)master_->take_events();
  // node 1 loses power for 0.5 s: missing after 0.35 s (not yet lost: a missing board may
  // come back as it was), its arm stopped, node 2's watchdog takes it to SAFE 0.1 s later
  feed_until(sp, 500, "", /*silent_node=*/1);
  EXPECT_TRUE(logged("node 1 missing (no heartbeat)"));
  EXPECT_FALSE(master_->lost(1));
  EXPECT_FALSE(master_->arm_usable(0));
  EXPECT_EQ(boards_[1].state, WB_STATE_SAFE);
  EXPECT_TRUE(master_->arm_usable(1));  // the left arm goes on
  // power back: the board boots DISABLED and stays so until the master's ENABLE
  restart(1);
  const double t_on = t_ * 1e-3;
  double enable_sent = -1, first_enabled = -1;
  for (int k = 0; k < 400 && first_enabled < 0; ++k) {
    const double e = feed_until(sp, 1, "rejoin: ENABLE to node 1 (DISABLED)");
    if (e >= 0 && enable_sent < 0) enable_sent = e;
    if (boards_[0].state == WB_STATE_ENABLED) first_enabled = t_ * 1e-3;
  }
  ASSERT_GE(enable_sent, 0) << "the master never sent ENABLE to the restarted board";
  EXPECT_TRUE(logged("node 1 lost (it reports DISABLED: it restarted): its arm is out until it "
                     "rejoins through the enable sequence"));
  ASSERT_GE(first_enabled, 0);
  EXPECT_GT(first_enabled, enable_sent);  // never before the master's ENABLE
  EXPECT_TRUE(logged("rejoin: CLEAR_FAULT to node 2 (SAFE)"));
  const double rejoined = feed_until(sp, 300, "right arm rejoined: nodes 1, 2 ENABLED again "
                                              "through the enable sequence");
  ASSERT_GE(rejoined, 0);
  // within two heartbeat periods (the first heartbeat after a restart carries a new counter and
  // may be rejected as out of sequence) and three telemetry periods (CLEAR_FAULT, then ENABLE,
  // each seen in the next TELEM_B)
  EXPECT_LT(rejoined - t_on, 2 * 0.100 + 3 * 0.005 + 1e-9);
  EXPECT_TRUE(master_->arm_usable(0));
  EXPECT_FALSE(master_->lost(1));
  // fed again: both boards ENABLED with the setpoint's stiffness, the watchdog not tripped
  EXPECT_EQ(boards_[0].state, WB_STATE_ENABLED);
  EXPECT_EQ(boards_[1].state, WB_STATE_ENABLED);
  EXPECT_NEAR(master_->telemetry(1).k_qi, 60.0, 1.0 / 16);
  EXPECT_NEAR(master_->telemetry(2).k_qi, 60.0, 1.0 / 16);
}

TEST_F(Rig, QuickRestartIsSeenByItsStateBeforeTheHeartbeatTimeout) {
  master_->set_rejoin(true);
  wb::JointSetpoint sp;
  sp.k_qi = 60;
  enable_and_feed(sp, 300);
  (void)master_->take_events();
  restart(3);  // a reset shorter than a tick: never missing, but DISABLED
  const double lost = feed_until(sp, 300, "node 3 lost (it reports DISABLED: it restarted): its "
                                          "arm is out until it rejoins through the enable sequence");
  ASSERT_GE(lost, 0);
  EXPECT_FALSE(master_->health(3).missing);
  EXPECT_TRUE(logged("rejoin: ENABLE to node 3 (DISABLED)"));
  EXPECT_TRUE(logged("left arm rejoined: nodes 3, 4 ENABLED again through the enable sequence"));
  EXPECT_FALSE(logged("rejoin: CLEAR_FAULT to node 4 (SAFE)"));  // node 4 kept being fed
  EXPECT_EQ(boards_[2].state, WB_STATE_ENABLED);
  EXPECT_EQ(boards_[3].state, WB_STATE_ENABLED);
  EXPECT_TRUE(master_->arm_usable(1));
}

TEST_F(Rig, WithoutRejoinARestartedBoardKeepsItsArmOut) {
  wb::JointSetpoint sp;  // rejoin is off by default
  sp.k_qi = 60;
  enable_and_feed(sp, 300);
  (void)master_->take_events();
  feed_until(sp, 500, "", 1);
  restart(1);
  feed_until(sp, 1000, "");
  EXPECT_TRUE(logged("node 1 lost (it reports DISABLED: it restarted): its arm is out (rejoin off)"));
  EXPECT_TRUE(logged("node 1 back"));
  EXPECT_FALSE(master_->arm_usable(0));  // back, but not through the enable sequence
  EXPECT_TRUE(master_->lost(1));
  EXPECT_EQ(boards_[0].state, WB_STATE_DISABLED);
  EXPECT_EQ(boards_[1].state, WB_STATE_SAFE);
  EXPECT_TRUE(master_->arm_usable(1));
  // an operator's explicit sequence still works: CLEAR_FAULT, then ENABLE, then it is fed
  master_->clear_fault(2);
  feed_until(sp, 20, "");
  master_->enable(1);
  master_->enable(2);
  feed_until(sp, 20, "");
  EXPECT_EQ(boards_[0].state, WB_STATE_ENABLED);
  EXPECT_EQ(boards_[1].state, WB_STATE_ENABLED);
  EXPECT_TRUE(logged("node 1 ENABLED again (an explicit ENABLE)"));
  EXPECT_TRUE(master_->arm_usable(0));
}

TEST_F(Rig, BoardOnlyMissingIsNotRejoinedAndItsPartnersSafeLatches) {
  // A board silent for a while that comes back as it was (a paused process, a link that
  // dropped its frames): it did not restart, so it is not lost and nothing is re-enabled; its
  // partner's watchdog SAFE latches, as the policy says (the master never clears it by
  // itself), and the arm stays out.
  master_->set_rejoin(true);
  wb::JointSetpoint sp;
  sp.k_qi = 60;
  enable_and_feed(sp, 300);
  (void)master_->take_events();
  feed_until(sp, 500, "", /*silent_node=*/1);
  ASSERT_TRUE(logged("node 1 missing (no heartbeat)"));
  ASSERT_EQ(boards_[1].state, WB_STATE_SAFE);
  feed_until(sp, 500, "");  // node 1 answers again, its state kept
  EXPECT_TRUE(logged("node 1 back"));
  // the ticks it missed broke its time base (FAULT TIMEBASE): kept, never cleared here
  EXPECT_EQ(boards_[0].state, WB_STATE_FAULT);
  EXPECT_FALSE(master_->lost(1));
  EXPECT_FALSE(logged("rejoin: ENABLE to node 1 (DISABLED)"));
  EXPECT_FALSE(logged("rejoin: CLEAR_FAULT to node 2 (SAFE)"));
  EXPECT_EQ(boards_[1].state, WB_STATE_SAFE);
  EXPECT_FALSE(master_->arm_usable(0));
}

}  // namespace
