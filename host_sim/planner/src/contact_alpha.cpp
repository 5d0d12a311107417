#include "wb/planner/contact_alpha.hpp"

#include <cmath>

namespace wb::planner {

ContactAlpha::ContactAlpha(const ArmModel& arm, const Mat2& k_c, const Mat2& k_cd, double rho,
                           double mu, const AlphaParams& ap, const ContactParams& cp)
    : arm_(arm), k_c_(k_c), k_cd_(k_cd), rho_(rho), mu_(mu), ap_(ap), cp_(cp) {}

double ContactAlpha::wall_distance(const Vec2& p) const {
  return (p.x() - mu_ * p.y() - rho_) / std::sqrt(1.0 + mu_ * mu_);
}

double ContactAlpha::update(double t, const Vec2& urdf_angles) {
  hand_ = forward_kinematics(arm_, paper_from_urdf(urdf_angles)).hand;
  const double d = wall_distance(hand_);
  const double dt_target = have_target_ ? (hand_ - target_).norm() : 0;  // distance to target
  if (!contact_) {
    double approach = 0, approach_target = 0;  // speeds toward the wall and the target
    if (have_prev_ && t > prev_t_) {
      approach = (d - prev_d_) / (t - prev_t_);
      approach_target = (prev_dt_ - dt_target) / (t - prev_t_);
    }
    if (approach_target > cp_.approach_min) approached_ = true;
    const bool rule_a = have_target_ && approached_ && dt_target > cp_.stop_tol &&
                        have_prev_ && approach_target < cp_.speed_tol;
    const bool rule_b = d > -cp_.wall_tol && have_prev_ && approach < cp_.speed_tol;
    if (rule_a || rule_b) {
      if (still_since_ < 0) still_since_ = t;
      if (t - still_since_ + 1e-12 >= cp_.hold_s) {
        contact_ = true;
        contact_t_ = t;
        p0_ = hand_;
      }
    } else {
      still_since_ = -1;
    }
    have_prev_ = true;
    prev_t_ = t;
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
