#include "wb/planner/contact_alpha.hpp"

#include <cmath>

namespace wb::planner {

ContactAlpha::ContactAlpha(const ArmModel& arm, const Mat2& k_c, const Mat2& k_cd, double rho,
                           double mu, const AlphaParams& ap, const ContactParams& cp)
    : arm_(arm), k_c_(k_c), k_cd_(k_cd), rho_(rho), mu_(mu), ap_(ap), cp_(cp) {}

double ContactAlpha::wall_distance(const Vec2& p, double rho, double mu) {
  return (p.x() - mu * p.y() - rho) / std::sqrt(1.0 + mu * mu);
}

double ContactAlpha::wall_distance(const Vec2& p) const { return wall_distance(p, rho_, mu_); }

double ContactAlpha::update(double t, const Vec2& urdf_angles, const WallMotion* wall,
                            double sample_t) {
  if (std::isnan(sample_t)) return contact_ ? last_.alpha : 1.0;  // nothing measured
  const double ts = sample_t >= 0 ? sample_t : t;  // the measurement's own time
  if (!contact_ && have_prev_ && ts <= prev_t_) return 1.0;  // nothing new measured
  hand_ = forward_kinematics(arm_, paper_from_urdf(urdf_angles)).hand;
  // the hand sphere's distance to the wall (0 touching, positive beyond it)
  const double d = (wall ? wall_distance(hand_, wall->rho, wall->mu) : wall_distance(hand_)) +
                   cp_.hand_radius;
  const double dt_target = have_target_ ? (hand_ - target_).norm() : 0;  // distance to target
  if (!contact_) {
    double approach = 0, approach_target = 0;  // speeds toward the wall and the target
    if (have_prev_ && ts > prev_t_) {
      approach = (d - prev_d_) / (ts - prev_t_);
      approach_target = (prev_dt_ - dt_target) / (ts - prev_t_);
    }
    if (approach_target > cp_.approach_min) approached_ = true;
    const bool rule_a = have_target_ && approached_ && dt_target > cp_.stop_tol &&
                        have_prev_ && approach_target < cp_.speed_tol;
    const bool rule_b = wall ? d > -cp_.touch_tol
                             : d > -cp_.wall_tol && have_prev_ && approach < cp_.speed_tol;
    const double hold = wall && rule_b ? cp_.touch_hold_s : cp_.hold_s;
    if (rule_a || rule_b) {
      if (still_since_ < 0) still_since_ = ts;
      if (ts - still_since_ + 1e-12 >= hold) {
        contact_ = true;
        contact_t_ = t;
        p0_ = hand_;
      }
    } else {
      still_since_ = -1;
    }
    have_prev_ = true;
    prev_t_ = ts;
    prev_d_ = d;
    prev_dt_ = dt_target;
    if (!contact_) {
      last_ = AlphaResult{};
      return 1.0;
    }
  }
  dp_ = hand_ - p0_;
  last_ = alpha_scaling(k_c_, k_cd_, dp_, ap_);  // eq. 20-23
  return last_.alpha;
}

}  // namespace wb::planner
