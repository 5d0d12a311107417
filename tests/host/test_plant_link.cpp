// test_plant_link.cpp - the simulation's lockstep link to the boards: four in-process boards
// closed around SEA plants track their setpoints; a missing board is named in the error; a
// board without power gets no SENSOR frame and gives no current, and powered again is a fresh
// board.
#include <gtest/gtest.h>

#include <cmath>

#include "can_master.hpp"
#include "plant_link.hpp"

extern "C" {
#include "wb_can_gen.h"
}

namespace {

struct Sea {
  double th = 0, th_dot = 0, q = 0, q_dot = 0;
  // COMAN arm SEA (models/coman/README.md), 1 ms in 10 substeps
  void step(double tau, double inertia) {
    const double Jm = 0.1387, Dm = 25.5, kf = 120.0, ds = 0.198, h = 1e-4;
    for (int i = 0; i < 10; ++i) {
      double ts = kf * (th - q) + ds * (th_dot - q_dot);
      th_dot += h * (tau - Dm * th_dot - ts) / Jm;
      q_dot += h * ts / inertia;
      th += h * th_dot;
      q += h * q_dot;
    }
  }
};

int32_t counts(double rad, double cpr) { return static_cast<int32_t>(std::lround(rad / (2 * M_PI) * cpr)); }

TEST(PlantLink, InprocBoardsTrackSetpointsInLockstep) {
  wb::InprocBoards boards({1, 2, 3, 4});
  wb::CanMaster master(boards.open_robot_endpoint(), {1, 2, 3, 4});
  const double target[5] = {0, 0.4, -0.6, 0.2, -1.0};
  const double inertia[5] = {0, 0.068, 0.010, 0.068, 0.010};
  Sea x[5];
  std::vector<wb::JointSensors> s(4);
  for (uint32_t t = 0; t < 1500; ++t) {
    if (t == 20) master.enable();
    if (t > 20 && t % 10 == 0) {
      for (int n = 1; n <= 4; ++n) {
        wb::JointSetpoint sp;
        sp.q_d = target[n];
        sp.k_qi = 120;
        master.send_setpoint(n, sp);
      }
    }
    for (int n = 1; n <= 4; ++n) {
      s[n - 1] = {counts(x[n].th, 1638400.0), counts(x[n].q, 262144.0)};
    }
    auto cmd = boards.exchange(t, s);
    for (int n = 1; n <= 4; ++n) x[n].step(cmd[n - 1].tau_m, inertia[n]);
    master.poll(t * 1e-3);
  }
  for (int n = 1; n <= 4; ++n) {
    EXPECT_NEAR(x[n].q, target[n], 0.005) << "node " << n;
    EXPECT_NEAR(master.telemetry(n).q, target[n], 0.005) << "node " << n;
    EXPECT_EQ(boards.board(n).state, WB_STATE_ENABLED);
  }
}

TEST(PlantLink, SilentBoardIsNamed) {
  // three boards answer on the plant bus, node 3 does not exist: the error names it
  wb::InprocBoards boards({1, 2, 4});
  wb_inproc_bus bus;
  wb_inproc_init(&bus);
  wb::BusPlant plant(wb_inproc_open(&bus, 0), {1, 2, 3, 4}, 0.05);
  std::vector<wb::JointSensors> s(4);
  try {
    plant.exchange(0, s);
    FAIL() << "no error for a missing board";
  } catch (const wb::BoardSilent& e) {
    EXPECT_EQ(e.node(), 1);  // nobody answers on this bus: the first silent one is named
    EXPECT_NE(std::string(e.what()).find("board 1 silent"), std::string::npos) << e.what();
  }
  try {
    wb::InprocBoards partial({1, 2, 4});
    std::vector<wb::JointSensors> three(3);
    (void)partial.exchange(0, three);
  } catch (...) {
    FAIL() << "three present boards must answer";
  }
}

TEST(PlantLink, UnpoweredBoardGivesNoCurrentAndBootsAfresh) {
  wb::InprocBoards boards({1, 2, 3, 4});
  wb::CanMaster master(boards.open_robot_endpoint(), {1, 2, 3, 4});
  std::vector<wb::JointSensors> s(4, {counts(0.1, 1638400.0), 0});  // a spring deflection
  wb::JointSetpoint sp;
  sp.k_qi = 120;
  uint32_t t = 0;
  auto run = [&](int ticks) {
    std::vector<wb::JointCommand> cmd;
    for (int k = 0; k < ticks; ++k, ++t) {
      if (t == 5) master.enable();
      if (t > 5 && t % 10 == 0)
        for (int n = 1; n <= 4; ++n) master.send_setpoint(n, sp);
      cmd = boards.exchange(t, s);
      master.poll(t * 1e-3);
    }
    return cmd;
  };
  auto cmd = run(100);
  ASSERT_EQ(boards.board(2).state, WB_STATE_ENABLED);
  ASSERT_GT(std::fabs(cmd[1].tau_m), 1.0);  // holding q_d = 0 against the deflection
  const uint32_t ticks_before = boards.board(2).tick;
  boards.set_powered(2, false);
  EXPECT_FALSE(boards.powered(2));
  cmd = run(50);
  EXPECT_EQ(cmd[1].tau_m, 0.0);  // no current
  EXPECT_EQ(cmd[1].state, -1);   // no ACTUATOR frame
  EXPECT_EQ(boards.board(2).tick, ticks_before);  // no tick reached it
  EXPECT_EQ(cmd[0].state, WB_STATE_ENABLED);      // the others go on
  boards.set_powered(2, true);
  cmd = run(1);
  EXPECT_EQ(cmd[1].state, WB_STATE_DISABLED);  // a fresh board: it boots, and stays DISABLED
  EXPECT_EQ(cmd[1].tau_m, 0.0);
  EXPECT_EQ(boards.board(2).tick, 1u);
  cmd = run(200);  // setpoints keep coming, but no ENABLE: it never enables itself
  EXPECT_EQ(cmd[1].state, WB_STATE_DISABLED);
  EXPECT_THROW(boards.set_powered(7, false), std::out_of_range);
}

TEST(PlantLink, BusPlantSendsNoSensorFrameToAnUnpoweredBoard) {
  wb_inproc_bus bus;
  wb_inproc_init(&bus);
  wb_bus* sim = wb_inproc_open(&bus, 0);
  wb_bus* probe = wb_inproc_open(&bus, 0);  // sees what the plant sends
  wb::BusPlant plant(sim, {1, 2}, 0.05);
  plant.set_powered(1, false);
  plant.set_powered(2, false);
  std::vector<wb::JointSensors> s(2);
  const std::vector<wb::JointCommand> cmd = plant.exchange(0, s);  // waits for nobody
  EXPECT_EQ(cmd[0].state, -1);
  EXPECT_EQ(cmd[1].tau_m, 0.0);
  wb_can_frame f;
  EXPECT_EQ(wb_bus_recv(probe, &f, 0), 0);
  plant.set_powered(2, true);  // powered again: it is waited for, and named when silent
  try {
    plant.exchange(1, s);
    FAIL() << "no error for the silent powered board";
  } catch (const wb::BoardSilent& e) {
    EXPECT_EQ(e.node(), 2);
  }
  ASSERT_EQ(wb_bus_recv(probe, &f, 0), 1);
  EXPECT_EQ(f.id, WB_SENSOR_ID_BASE + 2u);
}

}  // namespace
