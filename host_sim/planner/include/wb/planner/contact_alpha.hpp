// contact_alpha.hpp - alpha scaling as it runs on the robot: contact detection and eq. 20-23
// from the boards' joint telemetry, never from simulation ground truth.
//
// Contact rule (from the hand's motion): the hand is placed by forward kinematics of the measured
// link angles, in the shoulder frame (it moves with the trunk). Contact is either
//   (a) the wall stopped the hand short of its planned position: after the hand has approached
//       its target (set_target: the eq. 19 hand position) at more than approach_min, its speed
//       toward the target stays below speed_tol for hold_s while it is still more than stop_tol
//       from it (the wall met the hand before the planned posture was reached);
//   (b) the hand touches the wall line: its sphere (radius hand_radius around the wrist frame,
//       the 2R arm's end point) within touch_tol of the line for touch_hold_s. The line is the
//       robot's estimate of the wall in the shoulder frame now (update's `wall`: leg odometry and
//       IMU, host_sim/trial lean_estimator), or, without one, the configured line (rho, mu) of the
//       initial stance; without an estimate the hand must also have stopped approaching it
//       (speed toward the wall below speed_tol), since the trunk may have moved.
// A hand that reaches its target in the air (wall farther than planned) is not in contact. The
// hand position at that moment is the contact point p0; from then on each cycle dp = p - p0 and
// alpha = eq. 22 (alpha_scaling), which the caller sends to the arm's boards as one group frame
// (eq. 24 runs on the board). Before contact alpha is 1 (the optimized stiffness itself).
#pragma once

#include "wb/planner/alpha.hpp"
#include "wb/planner/arm2r.hpp"
#include "wb/planner/wall_motion.hpp"

namespace wb::planner {

struct ContactParams {
    double wall_tol = 0.01;     // m
    double speed_tol = 0.05;    // m/s toward the wall (b) or the target (a)
    double hold_s = 0.02;       // s
    double stop_tol = 0.03;     // m (a): above the arm's gravity sag at k_q 60 Nm/rad (~1.5 cm)
    double approach_min = 0.1;  // m/s (a): the hand was really moving toward its target
    double hand_radius = 0.03;  // m (b): the hand sphere around the wrist frame
    double touch_tol = 0.001;   // m (b): the hand at the wall (odometry error in simulation <= 0.3 mm)
    double touch_hold_s = 0.004;  // s (b) with an estimate: one telemetry period (5 ms) less 1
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
  // stopped, and rest angles nobody measured are not a hand either).
  double update(double t, const Vec2& urdf_angles, const WallMotion* wall = nullptr,
                double sample_t = -1);
  // The planned hand position (shoulder frame); enables rule (a).
  void set_target(const Vec2& hand) { target_ = hand, have_target_ = true; }
  // A new plan while reaching: its Cartesian stiffness (eq. 20-23 after contact) and hand.
  void set_plan(const Mat2& k_c, const Vec2& hand) { k_c_ = k_c, set_target(hand); }

  bool in_contact() const { return contact_; }
  double contact_time() const { return contact_t_; }
  const Vec2& contact_point() const { return p0_; }
  const Vec2& hand() const { return hand_; }
  const Vec2& dp() const { return dp_; }
  const AlphaResult& last() const { return last_; }
  // Signed distance of a point to the wall line, positive beyond the wall.
  double wall_distance(const Vec2& p) const;
  static double wall_distance(const Vec2& p, double rho, double mu);

 private:
  ArmModel arm_;
  Mat2 k_c_, k_cd_;
  double rho_, mu_;
  AlphaParams ap_;
  ContactParams cp_;
  bool contact_ = false, have_prev_ = false, have_target_ = false, approached_ = false;
  double contact_t_ = -1, still_since_ = -1, prev_t_ = 0, prev_d_ = 0, prev_dt_ = 0;
  Vec2 target_ = Vec2::Zero();
  Vec2 p0_ = Vec2::Zero(), hand_ = Vec2::Zero(), dp_ = Vec2::Zero();
  AlphaResult last_;
};

}  // namespace wb::planner
