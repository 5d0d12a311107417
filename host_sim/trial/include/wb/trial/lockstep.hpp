// lockstep.hpp - the simulation closed around the joint boards, one tick at a time.
//
// Each 1 ms tick (architecture: "one simulation tick drives everything in lockstep"):
//   1. the master (a CanMaster on the robot bus) sends what it sends this tick: ENABLE at
//      `enable_tick`, then every `setpoint_div` ticks a hold setpoint per node;
//   2. robot-bus sync (over SocketCAN: wait until the master's frames have looped back, so every
//      board has them queued before its next sensor frame: RobotBusSync);
//   3. sensors: the sim's raw encoder counts -> PlantLink::exchange(tick) -> motor torques, set
//      on the sim's SEAs;
//   4. Simulator::step() (1 ms of ODE);
//   5. master.poll(sim time): telemetry and heartbeats.
// The board runs its control step on the sensors of the start of the step, the sim integrates
// with the resulting torque: a one-step actuation delay, like a real sampled loop. Nothing in the
// loop reads a clock, so a run is deterministic over any transport.
//
// The master here is a stand-in for the planner (which comes later): it holds the arms at their
// initial posture with a low stiffness.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "can_master.hpp"
#include "plant_link.hpp"
#include "wb/sim/simulator.hpp"

extern "C" {
#include "wb_bus.h"
}

namespace wb::trial {

struct ArmHold {
    uint32_t enable_tick = 20;   // ENABLE broadcast at this tick (boards boot first)
    uint32_t setpoint_div = 10;  // a setpoint every 10 ticks (watchdog: 100)
    double k_qi = 10.0;          // [Nm/rad] active stiffness: k_q = 120*10/130 = 9.2 Nm/rad
    double c = 0.03;             // [s] damping constant (c k_q)
    double tau_cap = 20.0;       // [Nm]
};

// A wb_bus in front of the master's SocketCAN robot-bus endpoint (opened with recv_own): it
// remembers every frame the master sends, and sync() reads until all of them have looped back,
// keeping the boards' frames for the master's own recv. In-process buses need no sync.
class RobotBusSync {
public:
    explicit RobotBusSync(wb_bus* inner, long timeout_us = 2000000);
    wb_bus* bus() { return &iface_; }
    void sync();  // throws std::runtime_error when an own frame never comes back

private:
    static int send_cb(wb_bus* b, const wb_can_frame* f);
    static int recv_cb(wb_bus* b, wb_can_frame* f, long timeout_us);
    bool take_echo(const wb_can_frame& f);
    wb_bus iface_{};
    wb_bus* inner_;
    long timeout_us_;
    std::deque<wb_can_frame> pending_, kept_;
};

// The master side of a tick: what is sent before the plant exchange, and what runs after the
// physics step (reading telemetry, publishing state, planning). Implementations: HoldMaster
// (below), the planner hooks of wb-sim.
class TickHooks {
public:
    virtual ~TickHooks() = default;
    virtual void before_tick(uint32_t tick) = 0;
    virtual void after_step(uint32_t tick) = 0;
};

// The stand-in master: ENABLE at hold.enable_tick, then every setpoint_div ticks a hold
// setpoint per node at the node's link angle at t = 0; polls telemetry after each step.
class HoldMaster : public TickHooks {
public:
    HoldMaster(sim::Simulator& sim, CanMaster& master, std::vector<int> nodes, const ArmHold& hold);
    void before_tick(uint32_t tick) override;
    void after_step(uint32_t tick) override;
    double target(int node) const { return target_.at(node - 1); }  // [rad]

private:
    sim::Simulator& sim_;
    CanMaster& master_;
    std::vector<int> nodes_;
    ArmHold hold_;
    std::vector<double> target_;  // per sim node 1..4: the link angle at the start
};

class Lockstep {
public:
    // The node ids are the PlantLink's; `sync` may be null (in-process buses, or a master that
    // syncs itself).
    Lockstep(sim::Simulator& sim, PlantLink& plant, TickHooks& hooks, RobotBusSync* sync = nullptr);
    // With the stand-in master (HoldMaster) owned by the loop.
    Lockstep(sim::Simulator& sim, PlantLink& plant, CanMaster& master, const ArmHold& hold,
             RobotBusSync* sync = nullptr);
    void tick();
    uint32_t ticks() const { return tick_; }
    const std::vector<JointCommand>& last_commands() const { return cmd_; }
    double hold_target(int node) const;  // [rad]; only with the stand-in master

private:
    void check_nodes();  // node ids 1..4; sizes the sensor buffer

    sim::Simulator& sim_;
    PlantLink& plant_;
    std::unique_ptr<HoldMaster> own_hooks_;
    TickHooks* hooks_;
    RobotBusSync* sync_;
    uint32_t tick_ = 0;
    std::vector<JointSensors> sensors_;
    std::vector<JointCommand> cmd_;
};

// The comparison trajectory: one CSV row every `every` steps (10 ms at 1 kHz), fixed columns
// (header below), numbers printed with %.17g so equal runs give byte-identical files:
//   t, pelvis x y z qw qx qy qz, trunk_pitch, q_<joint> (model order), rhand xyz, lhand xyz
class TrajectoryWriter {
public:
    TrajectoryWriter(const std::string& path, const sim::Simulator& sim, uint64_t every = 10);
    ~TrajectoryWriter();
    TrajectoryWriter(const TrajectoryWriter&) = delete;
    TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
    void on_step(const sim::Simulator& sim);  // after each step (and once at t = 0)

private:
    std::FILE* f_ = nullptr;
    uint64_t every_;
};

}  // namespace wb::trial
