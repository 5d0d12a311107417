// arm_planner.hpp - the planner's decisions, cycle by cycle: the fall trigger (eq. 1), the arm
// posture and stiffness optimization (eq. 19) when it fires, and alpha (eq. 20-23) once each hand
// is on the wall. Pure logic in simulation time: measured inputs in, CAN commands and logged
// events out; the planner process wires it to LCM (IMU) and the CAN master (boards).
//
// Sequence:
//   IDLE      arms hang: posture `rest` (URDF angles), low stiffness rest_k_qi;
//   REACHING  the trigger fired: each arm gets its eq. 19 posture and stiffness (or, when no
//             posture reaches the wall, the solver's documented fallback: the closest reachable
//             posture with the best stiffness for it, flagged in the event);
//   CONTACT   per arm, once ContactAlpha sees the hand stopped on the wall: alpha every cycle.
// The wall of eq. 19 is the configured one in the shoulder frame of the initial stance
// (rho = L, mu), as in the paper's Fig. 4; the arms' compliance absorbs the trunk's motion.
// With arms disabled (the stabilizer-only control) the arms stay at rest whatever happens.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "wb/planner/contact_alpha.hpp"
#include "wb/planner/problem.hpp"
#include "wb/planner/trigger.hpp"

namespace wb::planner {

struct ArmPlannerConfig {
    double wall_distance = 0.30;  // L [m] (shoulder frame, initial stance)
    double wall_mu = 0.0;
    double x_star = 0.15;         // eq. 1
    double com_height = 0.39;     // eq. 1
    double debounce_s = 0.01;
    Mat2 k_cd = (Mat2() << 2000, 0, 0, 10000).finished();
    double k_qf = 120, k_qi_max = 120, k_qi_min = 1;
    double damping_c = 0.03;
    double tau_cap = 50;
    double alpha_min = 0.3;
    Method method = Method::kDefault;
    bool arms_enabled = true;
    Vec2 rest = Vec2(0.0, -0.1);  // URDF [ShSag, Elbj]: arms hanging
    double rest_k_qi = 10;
};

struct JointCommandOut {
    double q_d = 0, k_qi = 0, c = 0, tau_cap = 0;  // URDF convention, board units
};

struct PlannerEvent {
    double t;
    std::string kind;    // "trigger", "optimization", "contact", "alpha"
    std::string detail;  // human-readable, numbers included
};

struct PlannerOutput {
    // per arm (0 right: nodes 1, 2; 1 left: nodes 3, 4): shoulder pitch, elbow
    std::array<std::array<JointCommandOut, 2>, 2> joint{};
    std::array<double, 2> alpha{{1.0, 1.0}};
    std::array<bool, 2> send_alpha{{false, false}};
};

class ArmPlanner {
 public:
  explicit ArmPlanner(const ArmPlannerConfig& cfg);
  // One cycle: sim time, trunk pitch from the IMU (positive toward the wall), the measured
  // URDF angles of each arm. Returns the commands to send this cycle.
  PlannerOutput update(double t, double trunk_pitch, const std::array<Vec2, 2>& arm_angles);

  bool triggered() const { return trigger_.fired(); }
  const Result& optimization(int arm) const { return result_.at(arm); }
  const ContactAlpha* contact(int arm) const;
  std::vector<PlannerEvent> take_events();
  double threshold() const { return trigger_.threshold(); }

 private:
  void optimize(double t);

  ArmPlannerConfig cfg_;
  FallTrigger trigger_;
  std::array<Result, 2> result_{};
  std::vector<ContactAlpha> contact_;
  std::array<bool, 2> contact_logged_{{false, false}};
  std::vector<PlannerEvent> events_;
};

}  // namespace wb::planner
