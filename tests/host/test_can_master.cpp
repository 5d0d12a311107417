// test_can_master.cpp - the host CAN master against four boards in-process (the same board code
// and frames as on the robot): enable, setpoints and alpha arriving, NaN refused, saturation,
// and the health policy when a board goes missing.
#include <gtest/gtest.h>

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

  wb_inproc_bus robot_{}, plant_{};
  wb_board boards_[4];
  wb_bus *rb_[4], *pb_[4], *sim_;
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

}  // namespace
