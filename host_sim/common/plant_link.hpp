// plant_link.hpp - the simulation's side of the HIL plant bus: one lockstep exchange per tick.
//
// Each tick the simulation gives every joint board its emulated sensors (raw encoder counts, the
// tick) and gets back the motor command the board computed. Two implementations, the same
// frames: boards in-process (InprocBoards: the firmware application linked in, on the in-process
// bus, for fast runs and tests) and boards as processes on a bus (BusPlant: SocketCAN vcan1 to
// armjoint-board processes), which waits for every board's answer with a timeout and names the
// silent board in the error.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
#include "wb_board.h"
#include "wb_bus.h"
#include "wb_inproc_bus.h"
}

namespace wb {

struct JointSensors {
  int32_t motor_counts = 0;
  int32_t link_counts = 0;
};

struct JointCommand {
  double tau_m = 0;  // Nm
  int state = 0;     // board state reported with it
};

// A board did not answer in time (the message names it).
class BoardSilent : public std::runtime_error {
 public:
  BoardSilent(int node, const std::string& what) : std::runtime_error(what), node_(node) {}
  int node() const { return node_; }

 private:
  int node_;
};

class PlantLink {
 public:
  explicit PlantLink(size_t n_nodes) : off_(n_nodes, false) {}
  virtual ~PlantLink() = default;
  // One tick: sensors of nodes[i] in, commands out (same order as nodes()).
  virtual std::vector<JointCommand> exchange(uint32_t tick, const std::vector<JointSensors>& s) = 0;
  virtual const std::vector<int>& nodes() const = 0;
  // A board's power ([faults] board_kill_s): an unpowered board gets no SENSOR frame and is
  // not waited for; its motor gets no current (tau_m 0) and its state is reported as -1 (no
  // ACTUATOR frame). Powered again, it is a fresh board: BusPlant waits for its process again
  // (the supervisor restarts it first), InprocBoards boots it anew. (PilBoards does not honour
  // it: a QEMU board cannot be power-cycled in place, and wb-sim refuses --board-kill there.)
  void set_powered(int node, bool on);
  bool powered(int node) const;

 protected:
  // true: the board of nodes()[i] is off
  std::vector<bool> off_;
  size_t index_of(int node) const;
  virtual void on_power(size_t index, bool on) { (void)index, (void)on; }
};

// Sends SENSOR frames on `plant` and waits for every ACTUATOR frame (timeout_s per tick).
class BusPlant : public PlantLink {
 public:
  BusPlant(wb_bus* plant, std::vector<int> nodes, double timeout_s = 2.0);
  std::vector<JointCommand> exchange(uint32_t tick, const std::vector<JointSensors>& s) override;
  const std::vector<int>& nodes() const override { return nodes_; }

 private:
  wb_bus* plant_;
  std::vector<int> nodes_;
  double timeout_s_;
};

// Boards in this process: the firmware application for each node, on in-process robot and
// plant buses (float backend: the host build links one backend per process; board processes
// over vcan can run either). A CanMaster attaches with open_robot_endpoint().
class InprocBoards : public PlantLink {
 public:
  explicit InprocBoards(std::vector<int> nodes, uint32_t period_ns = 1000000u,
                        uint32_t watchdog_ticks = 100u);
  std::vector<JointCommand> exchange(uint32_t tick, const std::vector<JointSensors>& s) override;
  const std::vector<int>& nodes() const override { return nodes_; }
  // A new endpoint on the robot bus (for the master), receiving its own frames if asked.
  wb_bus* open_robot_endpoint(bool recv_own = false);
  const wb_board& board(int node) const;

 private:
  void on_power(size_t index, bool on) override;
  void drain(size_t index);
  std::vector<int> nodes_;
  std::unique_ptr<wb_inproc_bus> robot_, plant_;
  std::vector<std::unique_ptr<wb_board>> boards_;
  std::vector<wb_bus*> rb_, pb_;
  wb_bus* sim_ep_ = nullptr;
};

}  // namespace wb
