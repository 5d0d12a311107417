// pil_boards.hpp - the simulation's side of a processor-in-the-loop trial: four boards, each an
// emulated Cortex-M under QEMU (or its host twin wb-pil-board), each on its own Unix socket that
// carries the board's CAN frames as SLCAN (firmware/ports/qemu/wb_slcan.h).
//
// The bridge joins the lockstep like the in-process boards (plant_link.hpp InprocBoards): the
// robot bus is the in-process bus, where the master has its endpoint and each board has one
// with that board's acceptance filter. Per tick, for each board in node order: its queued
// robot-bus frames, then its SENSOR frame, go down its socket; then, in node order, every frame
// a board sends before its ACTUATOR frame (telemetry, heartbeat) goes onto the robot bus. That
// is the order in which InprocBoards services its boards, so the master sees the same frames at
// the same ticks.
//
// Malformed input from a board (a line wb_slcan_feed rejects, a BEL the board sends for a line
// it rejected) is counted per node, never forwarded.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "plant_link.hpp"

extern "C" {
#include "wb_slcan.h"
}

namespace wb::pil {

struct PilCounters {
  uint64_t to_board = 0;      // frames written to the board
  uint64_t from_board = 0;    // frames read from the board
  uint64_t bad_lines = 0;     // lines from the board the bridge rejected
  uint64_t board_errors = 0;  // BEL from the board: it rejected a line we sent
};

class PilBoards : public PlantLink {
 public:
  // sockets[i]: the Unix socket of nodes[i] (QEMU's -chardev socket,server=on). Connects (retry
  // for connect_s), opens each channel ("S8", "O"); tick_timeout_s per tick and board.
  PilBoards(std::vector<int> nodes, std::vector<std::string> sockets, double tick_timeout_s = 20,
            double connect_s = 20);
  // Closes every channel ("C": the board prints its counters and exits) and the sockets.
  ~PilBoards() override;
  std::vector<JointCommand> exchange(uint32_t tick, const std::vector<JointSensors>& s) override;
  const std::vector<int>& nodes() const override { return nodes_; }
  wb_bus* open_robot_endpoint(bool recv_own = false);
  const PilCounters& counters(size_t i) const { return links_.at(i).counters; }
  // "node N: to_board .. from_board .. bad_lines .. board_errors .." per board, one line each.
  std::string report() const;

 private:
  struct Link {
    int node = 0;
    std::string path;
    int fd = -1;
    wb_bus* ep = nullptr;  // the board's side of the in-process robot bus
    wb_slcan_rx rx{};
    std::string inbuf;     // bytes read, not yet fed
    PilCounters counters;
  };
  void connect_link(Link& l, double connect_s);
  void write_all(Link& l, const char* s, size_t n);
  // Reads from l until pred is true or the deadline passes; returns the next event.
  bool read_frame(Link& l, wb_can_frame* f, double timeout_s, uint32_t tick);
  void read_ack(Link& l, double timeout_s);

  std::vector<int> nodes_;
  std::unique_ptr<wb_inproc_bus> robot_;
  std::vector<Link> links_;
  double tick_timeout_s_;
};

}  // namespace wb::pil
