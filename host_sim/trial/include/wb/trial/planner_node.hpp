// planner_node.hpp - the planner as it runs on the robot's PC, one cycle per robot state
// message: the CAN master (enable, setpoints, alpha, health) around the ArmPlanner (eq. 1
// trigger, eq. 19 optimization, eq. 20-23 alpha), with every decision published on LCM in
// simulation time.
//
// One cycle (on_state, at the state rate: 500 Hz by default):
//   1. master.poll(t): the boards' telemetry and heartbeats received so far;
//   2. ENABLE broadcast once, at enable_time;
//   3. ArmPlanner::update(t, IMU pitch of the message, link angles from the boards' telemetry);
//   4. setpoints every setpoint_period (and at once when the planner's command changes), alpha
//      group frames every alpha_period once an arm is reaching;
//   5. over SocketCAN: wait until the frames have looped back (RobotBusSync), so every board has
//      them before its next tick;
//   6. publish: WB_EVENT (trigger, optimization, contact, master health), WB_PLAN (each
//      optimization, per arm), WB_ALPHA (per arm, every cycle after the trigger) and WB_PLANNER
//      (status; its state_seq answers the state message: the lockstep handshake).
// The inputs are the state message (the IMU) and the boards' frames only, never the
// simulation's ground truth, as on the robot. Nothing reads a clock: a run is deterministic.
#pragma once

#include <array>
#include <cstdint>
#include <lcm/lcm-cpp.hpp>
#include <memory>
#include <string>
#include <vector>

#include "can_master.hpp"
#include "wb/sim/event_log.hpp"
#include "wb/planner/arm_planner.hpp"
#include "wb/trial/hand_force.hpp"
#include "wb/trial/lean_estimator.hpp"
#include "wb/trial/lockstep.hpp"

namespace wallbrace {
class robot_state_t;
class planner_status_t;
}  // namespace wallbrace
namespace CLI {
class App;
}  // namespace CLI

namespace wb::trial {

struct PlannerChannels {
    std::string event = "WB_EVENT";
    std::string plan = "WB_PLAN";
    std::string alpha = "WB_ALPHA";
    std::string status = "WB_PLANNER";
};

struct PlannerNodeConfig {
    planner::ArmPlannerConfig arm;
    LeanSource lean_source = LeanSource::kShoulderCapture;  // x of eq. 1
    std::string model_path;         // URDF of the estimator (empty: the packaged model)
    double enable_time = 0.02;      // [s] ENABLE broadcast (the boards have booted)
    double setpoint_period = 0.01;  // [s] setpoint refresh (board watchdog: 0.1 s)
    double alpha_period = 0.004;    // [s] 250 Hz (issue: >= 200 Hz)
    // a board that restarts rejoins through the enable sequence (CanMaster::set_rejoin): an
    // arm is worth more to a falling robot than a latched SAFE (the sequence never clears FAULT)
    bool rejoin = true;
    // What the robot believes of the wall: it is at L + wall_belief_offset (arm.wall_distance is
    // the configured L, where the simulation puts it). The paper's robot knows it "with an
    // accuracy of a few centimeters"; eq. 1, eq. 19 and the estimator all use the belief.
    double wall_belief_offset = 0;  // [m]
    PlannerChannels channels;
};

// The configuration as the planner uses it: the wall at the robot's belief (L + offset).
PlannerNodeConfig believed(const PlannerNodeConfig& cfg);

// What the trial summary needs from the planner, kept as it runs.
struct PlannerRecord {
    double trigger_time = -1;
    std::array<double, 2> contact_time{{-1, -1}};
    std::array<double, 2> alpha_min{{2, 2}}, alpha_max{{-1, -1}};  // over in-contact cycles
    // in-contact cycles per arm with alpha at alpha_min, strictly between the bounds, at 1
    std::array<std::array<int64_t, 3>, 2> alpha_counts{};
    bool optimized = false;
    planner::Result result;  // arm 0's plan at the trigger
    // per arm: the plan in force at contact (the last re-plan), its wall line, how many plans
    std::array<planner::Result, 2> final_plan{};
    std::array<int, 2> plans{{0, 0}};
    // per arm: every change of the contact state (t, true: touched, false: left the wall)
    std::array<std::vector<std::pair<double, bool>>, 2> contact_changes;
    double max_lean = 0;     // theta of eq. 1 over the trial [rad]
    std::vector<std::string> master_events;
};

class PlannerNode {
 public:
  // robot: the master's robot-bus endpoint; lcm may be null (no publishing); sync: the
  // SocketCAN echo wait, null on in-process buses. nodes: boards present (1..4).
  PlannerNode(const PlannerNodeConfig& cfg, wb_bus* robot, lcm::LCM* lcm,
              RobotBusSync* sync = nullptr, std::vector<int> nodes = {1, 2, 3, 4});
  ~PlannerNode();
  PlannerNode(const PlannerNode&) = delete;
  PlannerNode& operator=(const PlannerNode&) = delete;

  void on_state(const wallbrace::robot_state_t& s);
  // The status of the last cycle (state_seq -1 before the first: the "I am up" answer).
  const wallbrace::planner_status_t& status() const { return *status_; }
  void publish_status();
  // Every message published from here on is also written to log (null: none; it must outlive
  // the node); with lcm null the messages go to the log only.
  void set_event_log(sim::EventLogWriter* log) { log_ = log; }

  const PlannerRecord& record() const { return rec_; }
  const CanMaster& master() const { return master_; }
  const planner::ArmPlanner& planner() const { return planner_; }

 private:
  void event(double t, const std::string& kind, int arm, double value, const std::string& detail);
  void publish_plan(const planner::ArmPlanner::PlanRecord& p);
  void publish_alpha(double t, int arm, const planner::PlannerOutput& out,
                     const std::array<planner::Vec2, 2>& angles);

  PlannerNodeConfig cfg_;
  CanMaster master_;
  planner::ArmPlanner planner_;
  LeanEstimator lean_;
  HandForceEstimator hand_force_;  // on lean_'s model
  std::array<HandForce, 2> force_{};
  lcm::LCM* lcm_;
  sim::EventLogWriter* log_ = nullptr;
  RobotBusSync* sync_;
  std::vector<int> nodes_;
  bool enabled_ = false;
  double next_setpoint_ = 0, next_alpha_ = 0;
  std::array<std::array<planner::JointCommandOut, 2>, 2> last_cmd_{};
  std::unique_ptr<wallbrace::planner_status_t> status_;
  int64_t seq_event_ = 0, seq_plan_ = 0, seq_alpha_ = 0, seq_status_ = 0;
  PlannerRecord rec_;
};

// ArmPlanner configuration and node timing from the command-line options shared by wb-sim
// (in-process planner) and wb-planner (planner process): one set of options, so both read a
// trial the same way. A bad value is a CLI11 error naming the option (see wb/trial/cli.hpp).
void add_planner_options(CLI::App& app, PlannerNodeConfig* cfg);

// What is wrong with a desired Cartesian stiffness K_Cd (empty: nothing): every entry finite,
// symmetric, positive definite, and every quantity the planner derives from it finite and
// positive (determinant, trace, the compliance K_Cd^-1 and its trace, the square root that the
// cost norms use). A matrix of 1e308 entries passes Sylvester's test (its determinant is
// +inf > 0) but its compliance is 0 and the alpha of eq. 22 NaN: refused here, by --kcd.
std::string kcd_problem(const planner::Mat2& k);

// Checks a parsed planner configuration as PlannerNode will use it (eq. 1 needs x* < L and
// h > 0; the node's periods), without opening a bus or LCM: the validate-only part of
// --check. Throws std::invalid_argument naming the option ("--x-star: ...").
void check_planner_config(const PlannerNodeConfig& cfg);

}  // namespace wb::trial
