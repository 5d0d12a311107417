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
  double d = wall_distance(hand_);
  if (!contact_) {
    double approach = 0;  // speed toward the wall, from the last cycle
    if (have_prev_ && t > prev_t_) approach = (d - prev_d_) / (t - prev_t_);
    bool near = d > -cp_.wall_tol;
    bool stopped = have_prev_ && approach < cp_.speed_tol;
    if (near && stopped) {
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
