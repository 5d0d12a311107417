#include "wb/planner/contact_alpha.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace wb::planner {

const char* dp_reference_name(DpReference r) {
  return r == DpReference::kPlan ? "plan" : "contact";
}

bool dp_reference_from_name(const char* name, DpReference* r) {
  if (std::strcmp(name, "plan") == 0) *r = DpReference::kPlan;
  else if (std::strcmp(name, "contact") == 0) *r = DpReference::kContact;
  else return false;
  return true;
}

ContactAlpha::ContactAlpha(const ArmModel& arm, const Mat2& k_c, const Mat2& k_cd, double rho,
                           double mu, const AlphaParams& ap, const ContactParams& cp)
    : arm_(arm), k_c_(k_c), k_cd_(k_cd), rho_(rho), mu_(mu), ap_(ap), cp_(cp) {}

double ContactAlpha::wall_distance(const Vec2& p, double rho, double mu) {
  return (p.x() - mu * p.y() - rho) / std::sqrt(1.0 + mu * mu);
}

double ContactAlpha::wall_distance(const Vec2& p) const { return wall_distance(p, rho_, mu_); }

void ContactAlpha::set_target(const Vec2& hand, const Vec2& q_urdf) {
  target_ = hand;
  target_urdf_ = q_urdf;
  have_target_ = true;
}

void ContactAlpha::set_target(const Vec2& hand) {
  Vec2 q;
  if (!inverse_kinematics(arm_, hand, +1, &q)) q = paper_from_urdf(Vec2::Zero());  // unreachable
  set_target(hand, urdf_from_paper(q));
}

std::vector<ContactChange> ContactAlpha::take_changes() {
  std::vector<ContactChange> c;
  c.swap(changes_);
  return c;
}

// Rules (a) and (b) of the first contact on one new measurement at ts (header); fn: the
// normal force when it decides (settled), else NaN.
bool ContactAlpha::first_contact_rules(double ts, double d, double dt_target, double fn) {
  double approach = 0, approach_target = 0;  // speeds toward the wall line and the target
  if (have_prev_ && ts > prev_t_) {
    approach = (d - prev_d_) / (ts - prev_t_);
    approach_target = (prev_dt_ - dt_target) / (ts - prev_t_);
  }
  if (approach_target > cp_.approach_min) approached_ = true;
  if (approach > cp_.approach_min) approached_wall_ = true;
  const bool stalled = have_prev_ && approach < cp_.speed_tol;  // no longer nearing the line
  const bool rule_a = have_target_ && approached_ && dt_target > cp_.stop_tol && have_prev_ &&
                      approach_target < cp_.speed_tol;
  bool rule_b;
  confirmed_ = false;
  if (estimated_) {
    // the wall stopped the hand at the line the robot believes (the estimate confirmed), or
    // within the belief's window of it, on the way to a target still farther (the wall nearer or
    // farther than believed), or the hand at rest pushes on it (the force)
    const bool near = std::fabs(d) <= cp_.wall_window;
    confirmed_ = stalled && std::fabs(d) <= cp_.touch_tol;
    rule_b = confirmed_ || (near && approached_wall_ && stalled && dt_target > cp_.stop_tol) ||
             (near && fn > cp_.touch_force);
  } else {
    rule_b = d > -cp_.wall_tol && stalled;
  }
  const double hold = estimated_ && rule_b ? cp_.touch_hold_s : cp_.hold_s;
  touch_rule_ = rule_b;
  if (!(rule_a || rule_b)) {
    still_since_ = -1;
    return false;
  }
  if (still_since_ < 0) still_since_ = ts;
  return ts - still_since_ + 1e-12 >= hold;
}

void ContactAlpha::begin(double t, double d) {
  contact_ = true;
  ++episodes_;
  p_episode_ = hand_;
  if (episodes_ == 1) {
    contact_t_ = t;
    p0_ = hand_;
    // The wall is where the hand found it: at the estimate when the hand stopped at the
    // estimated line (the sphere may be pressed into the wall by its contact's depth, which is
    // not the wall), else where it stopped or pushed within the belief's window (rule b), or
    // where the wall stopped the hand short of its target (rule a alone: the wall nearer).
    offset_ = confirmed_ ? 0.0 : touch_rule_ ? d : std::min(d, 0.0);
  }
  changes_.push_back({t, true, episodes_, hand_, d - offset_});
}

double ContactAlpha::update(double t, const Vec2& urdf_angles, const WallMotion* wall,
                            double sample_t) {
  ArmMeasurement m;
  m.urdf_angles = urdf_angles;
  m.wall = wall;
  m.sample_t = sample_t;
  return update(t, m);
}

double ContactAlpha::update(double t, const ArmMeasurement& m) {
  if (std::isnan(m.sample_t)) return contact_ ? last_.alpha : 1.0;  // nothing measured
  const double ts = m.sample_t >= 0 ? m.sample_t : t;  // the measurement's own time
  if (have_prev_ && ts <= prev_t_) return contact_ ? last_.alpha : 1.0;  // nothing new measured
  estimated_ = m.wall != nullptr;
  hand_ = forward_kinematics(arm_, paper_from_urdf(m.urdf_angles)).hand;
  // the hand sphere's distance to the wall line as estimated (0 touching, positive beyond it)
  const double mu = m.wall ? m.wall->mu : mu_;
  // (the sphere's radius along the line: r / |n_2| for a turned wall, sagittal_wall.hpp)
  const double d = (m.wall ? wall_distance(hand_, m.wall->rho, mu) : wall_distance(hand_)) +
                   cp_.hand_radius / cp_.normal_in_plane;
  // the wall's normal force on the hand: along the line's normal toward the robot, -(1, -mu),
  // over |n_2| for a turned wall (ContactParams::normal_in_plane)
  fn_ = m.force_valid
            ? -(m.force.x() - mu * m.force.y()) / std::sqrt(1 + mu * mu) / cp_.normal_in_plane
            : std::numeric_limits<double>::quiet_NaN();
  const double dt_target = have_target_ ? (hand_ - target_).norm() : 0;  // distance to target
  gap_ = d - offset_;
  const bool force = m.force_valid && m.force_settled;  // the force decides
  if (episodes_ == 0) {
    if (first_contact_rules(ts, d, dt_target, force ? fn_ : std::nan(""))) begin(t, d);
  } else {
    // on the line the first contact found: loss, and contact again
    const double dl = gap_;
    if (!contact_ && dl < -cp_.release_tol) away_ = true;  // the hand has really left the wall
    if (contact_ && force && fn_ >= cp_.touch_force && fn_ <= cp_.refine_force) {
      // pressed on the wall (its contact's depth well under 1 mm): the wall is where the hand
      // is; the learned line follows it (and the odometry's slow drift)
      offset_ += cp_.refine_gain * (d - offset_);
    }
    bool change;
    // The force, where it decides, is the better sensor: the learned line drifts with the
    // odometry (3.5 mm measured over a long contact) and carries the contact's depth. Off the
    // line with the force not settled (an impact) ends a contact only where the force, if
    // observable, does not say the hand pushes: after a strike the line can be a centimetre off
    // while the hand pushes 150 N (L = 0.40 m, 22 N s), and a contact ended there sends the arm
    // back to the plan's stiffness, which throws the robot back off the wall.
    if (contact_)
      change = force ? fn_ < cp_.release_force
                     : dl < -cp_.release_tol && !(m.force_valid && fn_ > cp_.touch_force);
    // pushing again on the wall, within the belief's window of the line: the line can be a
    // centimetre off after an impact (the odometry at the strike; 11 mm measured at L = 0.40 m
    // with the hand pushing 170 N), and the force says where the wall is (begin() below)
    else if (force) change = fn_ > cp_.touch_force && dl > -cp_.wall_window;
    else change = away_ && dl > -cp_.touch_tol;  // an impact, or no force at this posture
    if (!change) {
      still_since_ = -1;
    } else {
      if (still_since_ < 0) still_since_ = ts;
      const double hold = contact_ ? cp_.release_hold_s : cp_.touch_hold_s;
      if (ts - still_since_ + 1e-12 >= hold) {
        still_since_ = -1;
        if (contact_) {
          contact_ = false;
          away_ = dl < -cp_.release_tol;
          changes_.push_back({t, false, episodes_, hand_, dl});
        } else {
          if (force) offset_ = d;  // the wall is where the hand pushes on it
          begin(t, d);
        }
      }
    }
  }
  have_prev_ = true;
  prev_t_ = ts;
  prev_d_ = d;
  prev_dt_ = dt_target;
  if (cp_.dp_from == DpReference::kPlan && have_target_) {
    // the plan's posture where its impedance holds it under the arm's weight
    ref_ = forward_kinematics(arm_, paper_from_urdf(target_urdf_ + m.rest_offset)).hand;
  } else {
    ref_ = p_episode_;
  }
  if (!contact_) {
    last_ = AlphaResult{};
    return 1.0;
  }
  dp_ = hand_ - ref_;
  last_ = alpha_scaling(k_c_, k_cd_, dp_, ap_);  // eq. 20-23
  return last_.alpha;
}

}  // namespace wb::planner
