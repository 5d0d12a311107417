// arm_planner.hpp - the planner's decisions, cycle by cycle: the fall trigger (eq. 1), the arm
// posture and stiffness optimization (eq. 19) when it fires, and alpha (eq. 20-23) while each
// hand is on the wall. Pure logic in simulation time: measured inputs in, CAN commands and logged
// events out; the planner process wires it to LCM (IMU) and the CAN master (boards).
//
// Sequence:
//   IDLE      arms hang: posture `rest` (URDF angles), low stiffness rest_k_qi;
//   REACHING  the trigger fired (eq. 1 on the robot's lean): each arm gets its eq. 19 posture and
//             stiffness (or, when no posture reaches the wall, the solver's documented fallback:
//             the closest reachable posture with the best stiffness for it, flagged in the event);
//   CONTACT   per arm, while ContactAlpha sees the hand on the wall: alpha every cycle; a hand
//             that leaves the wall goes back to the planned stiffness (alpha 1) and is scaled
//             again when it touches again.
// The wall of eq. 19 (ReachWall):
//   kStanding (default): the wall as the robot knows it standing, the line x = mu z + rho with
//             rho = L, mu in the shoulder frame of the initial stance (the paper's Fig. 4 and
//             Sec. IV: "the position of the wall is known with an accuracy of a few
//             centimeters"). Planned once, at the trigger. The falling robot's hands meet the wall
//             before the posture is reached, and the arms' compliance takes the difference
//             ("the control scheme can handle variations in the distance to the wall and
//             different configurations reached after the push"); once the robot is back, the
//             hands are where the plan put them: on the wall.
//   kEstimated: the wall the hand will meet, the line in the arm's shoulder frame as the robot
//             estimates it (PlannerInput::wall), predicted for the moment the hand arrives
//             (reach_time: the drive-limited travel of the posture change) when `predict`, and
//             planned again every replan_period while the hand is on its way, since the trunk
//             keeps moving toward the wall. Without an estimate it is the configured wall.
// The hand is a sphere of hand_radius around the wrist frame (the 2R arm's end point): the plan
// puts that point hand_radius off the wall, so the sphere touches it.
// With arms disabled (the stabilizer-only control) the arms stay at rest whatever happens.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "wb/planner/contact_alpha.hpp"
#include "wb/planner/impact.hpp"
#include "wb/planner/problem.hpp"
#include "wb/planner/sagittal_wall.hpp"
#include "wb/planner/trigger.hpp"
#include "wb/planner/wall_motion.hpp"

namespace wb::planner {

enum class ReachWall { kStanding, kEstimated };
const char* reach_wall_name(ReachWall w);
bool reach_wall_from_name(const std::string& name, ReachWall* w);

// The desired stiffness and the damping in contact: the paper's (K_Cd as configured, one damping
// constant c) or chosen for each landing from the measured approach (impact.hpp).
enum class StiffnessMode { kPaper, kImpact };
const char* stiffness_mode_name(StiffnessMode m);
bool stiffness_mode_from_name(const std::string& name, StiffnessMode* m);

struct ArmPlannerConfig {
    double wall_distance = 0.30;  // L [m] (shoulder frame, initial stance)
    double wall_mu = 0.0;
    // The wall's yaw [rad] (sagittal_wall.hpp): L is then measured along its normal from the
    // midpoint of the shoulder axes, eq. 1 along that normal, and each arm plans for the wall's
    // line in its own sagittal plane. An arm whose plane is parallel to the wall stays at rest.
    double wall_yaw = 0.0;
    // Each arm's sagittal plane, its lateral offset from the midpoint of the shoulder axes [m]:
    // the plane the upper arm, elbow and wrist lie in (roll and yaw at 0), through the shoulder
    // roll joint: the 2013 URDF's RShSag origin y = -0.0825 m in DWYTorso plus RShLat's
    // y = -0.0733 m in RShp (the left arm mirrored).
    std::array<double, 2> shoulder_y{{-0.1558, 0.1558}};
    double x_star = 0.15;         // eq. 1
    double com_height = 0.39;     // eq. 1
    double debounce_s = 0.01;
    Mat2 k_cd = (Mat2() << 2000, 0, 0, 10000).finished();
    double k_qf = 120, k_qi_max = 120, k_qi_min = 1;
    double damping_c = 0.04;      // [s] the sampled arm loop's best least damping (core README)
    StiffnessMode stiffness_mode = StiffnessMode::kPaper;
    ImpactParams impact;          // kImpact (c_free is damping_c)
    double tau_cap = 50;
    double alpha_min = 0.3;
    Method method = Method::kDefault;
    bool arms_enabled = true;
    Vec2 rest = Vec2(0.0, -0.1);  // URDF [ShSag, Elbj]: arms hanging
    double rest_k_qi = 10;
    // The hand: a sphere around the wrist frame (the simulation's hand shape, robot_shapes.cpp).
    double hand_radius = 0.03;    // [m]
    // The wall eq. 19 is solved for (see the header). kEstimated only: where the hand will meet
    // the wall, predicted at its arrival, re-planned while reaching.
    ReachWall reach_wall = ReachWall::kStanding;
    bool predict = true;
    double replan_period = 0.01;  // [s] 0: plan once, at the trigger
    // Reach time of a posture change dq: reach_time_base + max |dq_j| / reach_speed. The drive's
    // no-load speed (9.76 rad/s: V_t / b_emf of the COMAN drive, host_sim/sim SeaConfig) bounds
    // the joint speed; the base is its acceleration to that speed at the 50 Nm rating through the
    // reflected 0.1387 kg m^2 (27 ms) rounded up. Measured on the SEA plant (tests/unit
    // test_sea_plant): a 0.86 rad step reaches 90% in 88 ms; this gives 118 ms to the end.
    double reach_time_base = 0.03;  // [s]
    double reach_speed = 9.76;      // [rad/s]
    // The reach is forward: eq. 15's shoulder range is cut at this URDF angle (positive swings
    // the arm backward), so that no plan or re-plan swings an arm back to meet the wall from
    // below (eq. 19's optimum jumps to such a posture for walls closer than ~0.13 m).
    double reach_shoulder_max = 0.0;  // [rad] URDF ShSag (the hanging arm)
    // Only postures whose drive-limited reach from the measured posture keeps the hand and the
    // elbow off the wall until they arrive (Problem::has_approach): with the wall near the
    // shoulder, the folded postures of eq. 19 are reached by swinging the forearm through the
    // wall line first, and the hand would strike the wall low, far from the plan.
    bool approach_clear = true;
    // A re-plan refines the plan, it does not replace it: one whose posture is more than
    // replan_max_jump from the plan in force on either joint is dropped (eq. 19's optimum jumps
    // between posture families as the wall comes closer), and re-planning stops once the hand
    // is within replan_freeze of its planned point (the last few ms of the reach).
    double replan_max_jump = 0.3;  // [rad]
    double replan_freeze = 0.02;   // [m]
    ContactParams contact;         // contact, loss, dp reference (hand_radius is set from above)
};

// What the planner measures each cycle.
struct PlannerInput {
    double lean = 0;                   // theta of eq. 1 (positive toward the wall) [rad]
    std::array<Vec2, 2> arm_angles{{Vec2::Zero(), Vec2::Zero()}};  // measured URDF [ShSag, Elbj]
    std::array<double, 2> arm_sample_t{-1, -1};  // when they were measured (< 0: now)
    bool wall_estimated = false;       // false: the configured wall, static (no estimate)
    std::array<WallMotion, 2> wall{};  // per arm: the wall line in its shoulder frame, now
    // per arm: the wall's force on the hand (shoulder frame) from the joint torques, when known
    std::array<bool, 2> hand_force_valid{{false, false}};    // observable at the posture
    std::array<bool, 2> hand_force_settled{{true, true}};    // the arm quasi-static
    std::array<Vec2, 2> hand_force{{Vec2::Zero(), Vec2::Zero()}};  // (Eigen does not zero itself)
    // per arm: the sag of the arm's weight at the stiffness in force, URDF (tau_g / k_q) [rad]
    std::array<Vec2, 2> rest_offset{{Vec2::Zero(), Vec2::Zero()}};
    // per arm: how it would land on the wall now (StiffnessMode::kImpact), when known
    bool impact_known = false;
    std::array<ImpactInput, 2> impact{};
};

struct JointCommandOut {
    double q_d = 0, k_qi = 0, c = 0, tau_cap = 0;  // URDF convention, board units
};

struct PlannerEvent {
    double t;
    std::string kind;    // "trigger", "optimization", "contact", "contact_lost", "impact"
    std::string detail;  // human-readable, numbers included
    int arm = -1;        // 0 right, 1 left; -1 both or none (the trigger)
    int episode = 0;     // contact, contact_lost: 1 the first contact, 2 the next ...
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
  // One cycle at sim time t. Returns the commands to send this cycle.
  PlannerOutput update(double t, const PlannerInput& in);
  // The same with the configured wall (no estimate): lean and the measured URDF angles.
  PlannerOutput update(double t, double lean, const std::array<Vec2, 2>& arm_angles);

  bool triggered() const { return trigger_.fired(); }
  // Whether an arm can touch the wall at all (its sagittal plane not parallel to it), and the
  // wall's line in that plane as the robot knows it standing (sagittal_wall.hpp).
  bool faces_wall(int arm) const { return faces_.at(arm); }
  const WallMotion& standing_wall(int arm) const { return standing_.at(arm); }
  // The plan in force for an arm (the latest re-plan), the first one (at the trigger), the wall
  // it was made for (rho, mu in the shoulder frame, the hand's center line), and how many plans.
  const Result& optimization(int arm) const { return result_.at(arm); }
  const Result& first_optimization(int arm) const { return first_.at(arm); }
  const WallMotion& planned_wall(int arm) const { return planned_wall_.at(arm); }
  int plans(int arm) const { return plans_.at(arm); }
  // Reach time of the change from the angles a to the plan r (URDF) [s].
  double reach_time(const Vec2& a, const Result& r) const;
  const ContactAlpha* contact(int arm) const;
  std::vector<PlannerEvent> take_events();
  // Every plan made since the last call (the trigger's and each re-plan), for the log.
  struct PlanRecord {
    double t;
    int arm;
    int index;          // 0: at the trigger
    double arrival;     // predicted reach time [s]
    WallMotion wall;    // the wall line it was made for (at the hand's arrival)
    Result result;
  };
  std::vector<PlanRecord> take_plans();
  double threshold() const { return trigger_.threshold(); }

 private:
  Problem problem_for(const WallMotion& w, const Vec2& from_urdf) const;
  // Eq. 19 for one arm against the wall it will meet (predicted at the hand's arrival).
  Result plan(int arm, const PlannerInput& in, WallMotion* used) const;
  void start(double t, const PlannerInput& in);
  void replan(double t, int arm, const PlannerInput& in);
  std::string describe(const Result& r) const;

  ArmPlannerConfig cfg_;
  FallTrigger trigger_;
  std::array<WallMotion, 2> standing_{};
  std::array<bool, 2> faces_{{true, true}};
  std::array<Result, 2> result_{}, first_{};
  std::array<WallMotion, 2> planned_wall_{};
  std::array<int, 2> plans_{{0, 0}};
  std::array<double, 2> next_replan_{{0, 0}};
  std::vector<ContactAlpha> contact_;
  std::array<double, 2> contact_c_{};  // the damping constant of each arm's contact
  std::vector<PlannerEvent> events_;
  std::vector<PlanRecord> plan_log_;
};

}  // namespace wb::planner
