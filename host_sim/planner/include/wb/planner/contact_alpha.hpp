// contact_alpha.hpp - alpha scaling as it runs on the robot: contact detection (touch, loss,
// touch again) and eq. 20-23 from the boards' joint telemetry, never from simulation ground
// truth.
//
// The hand is placed by forward kinematics of the measured link angles, in the shoulder frame
// (it moves with the trunk); d is its sphere's distance to the wall line (radius hand_radius
// around the wrist frame, the 2R arm's end point; 0 touching, positive beyond the line). The line
// is the robot's estimate of the wall in the shoulder frame now (ArmMeasurement::wall: leg
// odometry and IMU, host_sim/trial lean_estimator), or, without one, the configured line
// (rho, mu) of the initial stance. f_n is the wall's normal force on the hand as the robot
// estimates it from the SEA spring torques (ArmMeasurement::force, host_sim/trial hand_force.hpp),
// when given.
//
// First contact, either
//   (a) the wall stopped the hand short of its planned position: after the hand has approached
//       its target (set_target: the eq. 19 hand position) at more than approach_min, its speed
//       toward the target stays below speed_tol for hold_s while it is still more than stop_tol
//       from it (the wall met the hand before the planned posture was reached; the wall may be
//       nearer than the robot believes);
//   (b) the hand touches the wall line: d > -touch_tol for touch_hold_s. Without an estimate the
//       hand must also have stopped approaching the line (speed toward it below speed_tol), since
//       the trunk may have moved.
// (The force estimate is quasi-static, wrong while the arm swings: the first contact is judged
// by the hand's motion.) A hand that reaches its target in the air is not in contact.
// The first contact fixes where the wall is: the line through the sphere's front point at that
// moment, parallel to the estimate (wall_offset: the estimate's error along the normal as the
// hand found it; 0 when rule (b) found the estimate right). From then on:
//   loss:   where the force decides, f_n < release_force; where it does not (an impact, a posture
//           where it is not observable), d < -release_tol on the learned line; on every new
//           measurement for release_hold_s: the hand has left the wall (the robot was pushed
//           back, the arm came off). A hand resting on the wall without pushing has left it too:
//           it carries nothing, and its stiffness goes back to the plan's;
//   again:  where the force decides, the hand pushes again (f_n > touch_force) within the
//           belief's window of the learned line, and the line is learned again where it pushes
//           (after an impact the line can be a centimetre off); where it does not (an impact,
//           or a posture where it is not observable), d > -touch_tol once the hand has been
//           more than release_tol off the line since the loss (a hand that stopped pushing but
//           rests where it was has not come back); either for touch_hold_s.
//   Off the line with the force unsettled ends a contact only where an observable force does
//   not say the hand pushes (f_n <= touch_force).
// The force decides only where its estimate holds: the arm quasi-static (force_settled; not in
// an impact, whose accelerations the telemetry does not resolve).
// In contact each cycle dp = p - p_ref and alpha = eq. 22 (alpha_scaling), which the caller sends
// to the arm's boards as one group frame (eq. 24 runs on the board). p_ref (DpReference):
//   kPlan (default): where the arm's impedance holds the hand when nothing but its own weight
//       loads it, the plan's posture plus the sag of the weight at the joint stiffness in force
//       (ArmMeasurement::rest_offset): x_d, the "equilibrium position" of the paper's eq. 4, so
//       that dp is the displacement the wall's force causes and K_C dp the arm's force (eq. 20);
//   kContact: the hand where the contact began (the reading of "the displacement since the hand
//       landed"; host_sim/planner/README.md "Alpha" compares the two).
// Out of contact alpha is 1: the optimized stiffness itself.
#pragma once

#include <vector>

#include "wb/planner/alpha.hpp"
#include "wb/planner/arm2r.hpp"
#include "wb/planner/wall_motion.hpp"

namespace wb::planner {

enum class DpReference { kPlan, kContact };
const char* dp_reference_name(DpReference r);
bool dp_reference_from_name(const char* name, DpReference* r);

// What the robot measures of one arm in one planner cycle.
struct ArmMeasurement {
    Vec2 urdf_angles = Vec2::Zero();  // link angles [ShSag, Elbj] (URDF) [rad]
    // When they were measured (the older of the two joints' last telemetry; < 0: at the cycle's
    // time; NaN: nothing measured yet, e.g. a board that never answered).
    double sample_t = -1;
    const WallMotion* wall = nullptr;  // the wall line in the shoulder frame now (null: none)
    // The wall's force on the hand is observable at this posture (force); and it is settled: the
    // arm quasi-static, as its estimate assumes (not in an impact). Observable but unsettled:
    // the force decides nothing this cycle (nor does the geometry stand in for it).
    bool force_valid = false;
    bool force_settled = true;
    Vec2 force = Vec2::Zero();         // on the hand, shoulder frame (x, z) [N]
    // URDF joint offset of the arm's own weight at the stiffness in force (tau_g / k_q): the
    // posture the impedance holds is the setpoint plus this [rad]
    Vec2 rest_offset = Vec2::Zero();
};

struct ContactParams {
    double wall_tol = 0.01;     // m
    double speed_tol = 0.05;    // m/s toward the wall (b) or the target (a)
    double hold_s = 0.02;       // s
    double stop_tol = 0.03;     // m (a): above the arm's gravity sag at k_q 60 Nm/rad (~1.5 cm)
    double approach_min = 0.1;  // m/s (a): the hand was really moving toward its target
    double hand_radius = 0.03;  // m (b): the hand sphere around the wrist frame
    // |n_2| of the wall in the arm's plane (sagittal_wall.hpp; 1 for a wall square to it): the
    // sphere touches the plane r / |n_2| off the line, and the wall's normal force f_n shows in
    // the plane as f_n |n_2| along the line's normal, so the force rules divide by it (friction along a turned wall leaks into that direction too, up
    // to mu_f f_n sin(yaw) cos(yaw) / sqrt(cos^2 yaw + mu^2), mu_f the friction coefficient and
    // mu the incline: not separable with the planar arm's two spring torques)
    double normal_in_plane = 1.0;
    double touch_tol = 0.001;   // m (b): the hand at the wall (odometry error in simulation <= 0.3 mm)
    // (b) with an estimate: how far from it the wall may be, the robot knowing it "with an
    // accuracy of a few centimeters" (the paper, Sec. I) [m]
    double wall_window = 0.05;
    double touch_hold_s = 0.004;  // s (b) with an estimate: one telemetry period (5 ms) less 1
    // Loss: the sphere this far off the learned wall line, or its normal force below
    // release_force, on every new measurement for release_hold_s: two telemetry periods, so that
    // one outlying force estimate (single samples 2-6 N off, measured when the odometry's foot
    // contact switches corners) ends no contact. The line is known to about 1 mm in an impact
    // (the contact's own depth, 0.3-1 mm at 30-100 N on the 1e5 N/m contact spring, host_sim/sim
    // README "Contacts", and the odometry's error while the feet roll: up to 1.3 mm measured), so
    // release_tol is 3 mm: the force ends a contact on time, the line only a hand clearly gone.
    double release_tol = 0.003;     // m
    double release_hold_s = 0.01;   // s
    // The normal force the estimate must fall below (loss) or exceed (contact again) [N]. Its
    // error on quasi-static samples, measured against the simulation's contact force on the paper
    // trial at L = 0.30 and 0.35 m: median 0.15-0.25 N, 90th percentile 1.2-1.3 N (host_sim/
    // planner/README.md "Contact"). A hand pushing less than 1 N carries nothing of the robot.
    double release_force = 1.0;
    double touch_force = 4.0;
    // While the hand presses on the wall with touch_force .. refine_force (its contact's depth
    // 0.04 .. 0.5 mm on the simulation's 1e5 N/m contact spring), the learned line moves toward it
    // by refine_gain of the difference each measurement.
    double refine_force = 50.0;
    double refine_gain = 0.2;
    DpReference dp_from = DpReference::kPlan;
};

// One change of the contact state, for the caller's log.
struct ContactChange {
    double t;       // the planner cycle that decided it
    bool on;        // true: the hand touched (first or again); false: it left the wall
    int episode;    // 1 for the first contact, 2 for the next ... (a loss ends the current one)
    Vec2 hand;      // the hand (shoulder frame) at that moment
    double d;       // its sphere's distance to the learned wall line (first contact: to the line
                    // as estimated) [m]
};

class ContactAlpha {
 public:
  // k_c: the optimized Cartesian stiffness; k_cd: the desired one; wall x = mu z + rho.
  ContactAlpha(const ArmModel& arm, const Mat2& k_c, const Mat2& k_cd, double rho, double mu,
               const AlphaParams& ap = {}, const ContactParams& cp = {});
  // One cycle at sim time t with the measured URDF angles [ShSag, Elbj] and, when the robot
  // estimates it, the wall line in the shoulder frame now; returns the alpha to send. Call at
  // >= 200 Hz. sample_t: when the angles were measured (the older of the two joints' last
  // telemetry; < 0: at t; NaN: nothing measured yet, e.g. a board that never answered). The
  // contact rules judge the hand's motion between measurements, on their own times: a cycle
  // without a new measurement decides nothing (lost or late telemetry is not a hand that
  // stopped, or left, and rest angles nobody measured are not a hand either).
  double update(double t, const ArmMeasurement& m);
  // The same with the angles, the wall and the sample time only (no force estimate, no sag).
  double update(double t, const Vec2& urdf_angles, const WallMotion* wall = nullptr,
                double sample_t = -1);
  // The planned hand position (shoulder frame) and posture (URDF): enables rule (a); the dp
  // reference (kPlan) is that posture under the arm's weight.
  void set_target(const Vec2& hand, const Vec2& q_urdf);
  void set_target(const Vec2& hand);  // posture by inverse kinematics (elbow-flexion branch)
  // A new plan while reaching: its Cartesian stiffness (eq. 20-23 after contact), hand, posture.
  void set_plan(const Mat2& k_c, const Vec2& hand, const Vec2& q_urdf) {
    k_c_ = k_c, set_target(hand, q_urdf);
  }

  // The desired stiffness eq. 20-23 match the arm to (the impact mode changes it per landing).
  void set_desired(const Mat2& k_cd) { k_cd_ = k_cd; }
  const Mat2& desired() const { return k_cd_; }
  const Mat2& obtained() const { return k_c_; }

  bool in_contact() const { return contact_; }  // now
  bool touched() const { return episodes_ > 0; }  // ever
  int episodes() const { return episodes_; }
  double contact_time() const { return contact_t_; }  // the first contact (-1: none)
  const Vec2& contact_point() const { return p0_; }   // the hand at the first contact
  const Vec2& hand() const { return hand_; }
  const Vec2& dp() const { return dp_; }              // the last one in contact
  const Vec2& reference() const { return ref_; }      // p_ref of the last dp
  double normal_force() const { return fn_; }         // the last f_n estimate (NaN: none) [N]
  // the wall line learned at the first contact (refined, and learned again at a contact by
  // force) against the estimate [m]
  double wall_offset() const { return offset_; }
  // The last measured sphere distance to the line the rules use (positive beyond it) [m].
  double wall_gap() const { return gap_; }
  const AlphaResult& last() const { return last_; }
  std::vector<ContactChange> take_changes();
  // Signed distance of a point to the wall line, positive beyond the wall.
  double wall_distance(const Vec2& p) const;
  static double wall_distance(const Vec2& p, double rho, double mu);

 private:
  bool first_contact_rules(double ts, double d, double dt_target, double fn);
  void begin(double t, double d);

  ArmModel arm_;
  Mat2 k_c_, k_cd_;
  double rho_, mu_;
  AlphaParams ap_;
  ContactParams cp_;
  bool contact_ = false, have_prev_ = false, have_target_ = false, approached_ = false;
  bool estimated_ = false;   // this measurement came with the robot's wall estimate
  bool touch_rule_ = false;  // rule (b) held on the last measurement before the first contact
  bool confirmed_ = false;   // ... at the estimated line itself (the estimate confirmed)
  bool approached_wall_ = false;  // the hand has neared the wall line at > approach_min
  bool away_ = false;        // since the last loss the hand has been release_tol off the wall
  int episodes_ = 0;
  double contact_t_ = -1, still_since_ = -1, prev_t_ = 0, prev_d_ = 0, prev_dt_ = 0;
  double offset_ = 0, gap_ = 0;
  Vec2 target_ = Vec2::Zero();
  Vec2 p0_ = Vec2::Zero(), p_episode_ = Vec2::Zero(), hand_ = Vec2::Zero(), dp_ = Vec2::Zero();
  Vec2 ref_ = Vec2::Zero(), target_urdf_ = Vec2::Zero();
  double fn_ = 0;
  AlphaResult last_;
  std::vector<ContactChange> changes_;
};

}  // namespace wb::planner
