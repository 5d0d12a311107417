#include "plant_link.hpp"

#include <chrono>

#include "can_codec.hpp"

extern "C" {
#include "wb_board_io.h"
}

namespace wb {

size_t PlantLink::index_of(int node) const {
  const std::vector<int>& n = nodes();
  for (size_t i = 0; i < n.size(); ++i)
    if (n[i] == node) return i;
  throw std::out_of_range("plant: no board of node " + std::to_string(node) + " on this plant");
}

void PlantLink::set_powered(int node, bool on) {
  const size_t i = index_of(node);
  if (off_[i] == !on) return;
  off_[i] = !on;
  on_power(i, on);
}

bool PlantLink::powered(int node) const {
  const size_t i = index_of(node);
  return !off_[i];
}

BusPlant::BusPlant(wb_bus* plant, std::vector<int> nodes, double timeout_s)
    : PlantLink(nodes.size()), plant_(plant), nodes_(std::move(nodes)), timeout_s_(timeout_s) {}

std::vector<JointCommand> BusPlant::exchange(uint32_t tick, const std::vector<JointSensors>& s) {
  if (s.size() != nodes_.size()) throw std::invalid_argument("BusPlant: one sensor set per node");
  const wb_frame_type& sensor = frame_type("SENSOR");
  const wb_frame_type& actuator = frame_type("ACTUATOR");
  std::vector<JointCommand> out(nodes_.size());
  std::vector<bool> got(nodes_.size(), false);
  size_t n_got = 0;
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (off_[i]) {  // unpowered: no current, nothing to wait for
      out[i].state = -1;
      got[i] = true;
      ++n_got;
      continue;
    }
    int32_t raw[WB_SENSOR_NSIG] = {s[i].motor_counts, s[i].link_counts,
                                   static_cast<int32_t>(tick & 255u)};
    wb_can_frame f;
    wb_encode(sensor.desc, sensor.id_base + static_cast<uint32_t>(nodes_[i]), raw, &f);
    if (wb_bus_send(plant_, &f) < 0) {
      throw std::runtime_error("plant bus: cannot send the sensor frame of node " +
                               std::to_string(nodes_[i]));
    }
  }
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s_);
  while (n_got < nodes_.size()) {
    auto left = std::chrono::duration_cast<std::chrono::microseconds>(
                    deadline - std::chrono::steady_clock::now()).count();
    wb_can_frame f;
    int r = left > 0 ? wb_bus_recv(plant_, &f, static_cast<long>(left)) : 0;
    if (r <= 0) {
      for (size_t i = 0; i < nodes_.size(); ++i) {
        if (!got[i]) {
          throw BoardSilent(nodes_[i], "board " + std::to_string(nodes_[i]) +
                                           " silent: no actuator frame for tick " +
                                           std::to_string(tick) + " within " +
                                           std::to_string(timeout_s_) + " s");
        }
      }
    }
    if (r != 1) continue;
    unsigned idx = 0;
    if (frame_type_of(f.id, &idx) != &actuator) continue;
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (static_cast<unsigned>(nodes_[i]) != idx || got[i]) continue;
      Decoded d = decode(actuator, f);
      if (d.status != WB_OK || d.raw[WB_ACTUATOR_AC_TICK] != static_cast<int32_t>(tick & 255u)) {
        continue;  // a stale or damaged answer does not count as the answer to this tick
      }
      out[i].tau_m = d.value[WB_ACTUATOR_AC_TAU_M];
      out[i].state = d.raw[WB_ACTUATOR_AC_STATE];
      got[i] = true;
      ++n_got;
    }
  }
  return out;
}

InprocBoards::InprocBoards(std::vector<int> nodes, uint32_t period_ns, uint32_t watchdog_ticks)
    : PlantLink(nodes.size()),
      nodes_(std::move(nodes)),
      robot_(std::make_unique<wb_inproc_bus>()),
      plant_(std::make_unique<wb_inproc_bus>()) {
  wb_inproc_init(robot_.get());
  wb_inproc_init(plant_.get());
  for (int n : nodes_) {
    wb_board_config cfg;
    wb_board_default_config(&cfg, static_cast<uint8_t>(n));
    cfg.period_ns = period_ns;
    cfg.watchdog_ticks = watchdog_ticks;
    auto b = std::make_unique<wb_board>();
    wb_board_init(b.get(), &cfg);
    wb_bus* rb = wb_inproc_open(robot_.get(), 0);
    wb_bus* pb = wb_inproc_open(plant_.get(), 0);
    if (!rb || !pb) throw std::runtime_error("InprocBoards: out of in-process endpoints");
    uint32_t ids[4];
    unsigned k = wb_board_rx_ids(&cfg, ids, 4);
    for (unsigned i = 0; i < k; ++i) wb_inproc_add_filter(rb, ids[i], 0x7FF);
    wb_inproc_add_filter(pb, WB_SENSOR_ID_BASE + static_cast<uint32_t>(n), 0x7FF);
    boards_.push_back(std::move(b));
    rb_.push_back(rb);
    pb_.push_back(pb);
  }
  sim_ep_ = wb_inproc_open(plant_.get(), 0);
}

std::vector<JointCommand> InprocBoards::exchange(uint32_t tick,
                                                 const std::vector<JointSensors>& s) {
  // the same frames as over SocketCAN: sensors out, every board serviced once, answers back
  const wb_frame_type& sensor = frame_type("SENSOR");
  for (size_t i = 0; i < nodes_.size(); ++i) {
    int32_t raw[WB_SENSOR_NSIG] = {s.at(i).motor_counts, s.at(i).link_counts,
                                   static_cast<int32_t>(tick & 255u)};
    wb_can_frame f;
    wb_encode(sensor.desc, sensor.id_base + static_cast<uint32_t>(nodes_[i]), raw, &f);
    wb_bus_send(sim_ep_, &f);
  }
  for (size_t i = 0; i < boards_.size(); ++i) {
    if (off_[i]) {
      drain(i);  // an unpowered board hears nothing
      continue;
    }
    (void)wb_board_service(boards_[i].get(), rb_[i], pb_[i]);
  }
  std::vector<JointCommand> out(nodes_.size());
  const wb_frame_type& actuator = frame_type("ACTUATOR");
  std::vector<bool> got(nodes_.size(), false);
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (!off_[i]) continue;
    out[i].state = -1;
    got[i] = true;
  }
  wb_can_frame f;
  while (wb_bus_recv(sim_ep_, &f, 0) == 1) {
    unsigned idx = 0;
    if (frame_type_of(f.id, &idx) != &actuator) continue;
    for (size_t i = 0; i < nodes_.size(); ++i) {
      if (static_cast<unsigned>(nodes_[i]) == idx) {
        Decoded d = decode(actuator, f);
        out[i].tau_m = d.value[WB_ACTUATOR_AC_TAU_M];
        out[i].state = d.raw[WB_ACTUATOR_AC_STATE];
        got[i] = d.status == WB_OK;
      }
    }
  }
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (!got[i]) {
      throw BoardSilent(nodes_[i], "board " + std::to_string(nodes_[i]) +
                                       " (in-process) gave no actuator frame for tick " +
                                       std::to_string(tick));
    }
  }
  return out;
}

void InprocBoards::drain(size_t i) {
  wb_can_frame f;
  while (wb_bus_recv(rb_[i], &f, 0) == 1) {
  }
  while (wb_bus_recv(pb_[i], &f, 0) == 1) {
  }
}

void InprocBoards::on_power(size_t i, bool on) {
  drain(i);
  if (!on) return;
  // a power cycle: the same configuration, a fresh board (BOOT, DISABLED on its first tick)
  const wb_board_config cfg = boards_[i]->cfg;
  wb_board_init(boards_[i].get(), &cfg);
}

wb_bus* InprocBoards::open_robot_endpoint(bool recv_own) {
  wb_bus* e = wb_inproc_open(robot_.get(), recv_own ? 1 : 0);
  if (!e) throw std::runtime_error("InprocBoards: out of in-process endpoints");
  return e;
}

const wb_board& InprocBoards::board(int node) const {
  for (size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i] == node) return *boards_[i];
  }
  throw std::out_of_range("InprocBoards: no node " + std::to_string(node));
}

}  // namespace wb
