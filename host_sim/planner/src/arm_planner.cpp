#include "wb/planner/arm_planner.hpp"

#include <cstdio>

#include "wb/planner/solver.hpp"

namespace wb::planner {


ArmPlanner::ArmPlanner(const ArmPlannerConfig& cfg)
    : cfg_(cfg),
      trigger_(trigger_threshold(cfg.wall_distance, cfg.x_star, cfg.com_height), cfg.debounce_s) {}

const ContactAlpha* ArmPlanner::contact(int arm) const {
  return contact_.empty() ? nullptr : &contact_.at(arm);
}

std::vector<PlannerEvent> ArmPlanner::take_events() {
  std::vector<PlannerEvent> e;
  e.swap(events_);
  return e;
}

void ArmPlanner::optimize(double t) {
  Problem p;
  p.rho = cfg_.wall_distance;
  p.mu = cfg_.wall_mu;
  p.k_cd = cfg_.k_cd;
  p.k_qf = Vec2::Constant(cfg_.k_qf);
  p.k_qi_max = Vec2::Constant(cfg_.k_qi_max);
  p.k_qi_min = Vec2::Constant(cfg_.k_qi_min);
  SolveOptions o;
  o.method = cfg_.method;
  Result r = solve(p, o);  // eq. 19 (both arms are the same planar problem)
  result_ = {r, r};
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "method %s status %s%s: q [%.4f, %.4f] (URDF [%.4f, %.4f]) k_qi [%.2f, %.2f] "
                "cost %.4g, %.1f us",
                method_name(r.method), status_name(r.status), r.fallback ? " (fallback)" : "",
                r.q.x(), r.q.y(), r.q_urdf.x(), r.q_urdf.y(), r.k_qi.x(), r.k_qi.y(), r.cost,
                r.solve_time_us);
  events_.push_back({t, "optimization", buf});
  AlphaParams ap;
  ap.alpha_min = cfg_.alpha_min;
  contact_.clear();
  for (int arm = 0; arm < 2; ++arm) {
    contact_.emplace_back(p.arm, r.k_c, cfg_.k_cd, cfg_.wall_distance, cfg_.wall_mu, ap);
    contact_.back().set_target(r.hand);
  }
}

PlannerOutput ArmPlanner::update(double t, double trunk_pitch,
                                 const std::array<Vec2, 2>& arm_angles) {
  PlannerOutput out;
  if (trigger_.update(t, trunk_pitch)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "trunk pitch %.4f rad above theta_th %.4f rad (eq. 1) since %.3f s",
                  trunk_pitch, trigger_.threshold(), trigger_.crossing_time());
    events_.push_back({t, "trigger", buf});
    if (cfg_.arms_enabled) optimize(t);
  }
  for (int arm = 0; arm < 2; ++arm) {
    auto& j = out.joint[arm];
    if (!trigger_.fired() || !cfg_.arms_enabled || contact_.empty()) {
      for (int k = 0; k < 2; ++k) {
        j[k] = {cfg_.rest[k], cfg_.rest_k_qi, cfg_.damping_c, cfg_.tau_cap};
      }
      continue;
    }
    const Result& r = result_[arm];
    for (int k = 0; k < 2; ++k) {
      j[k] = {r.q_urdf[k], r.k_qi[k], cfg_.damping_c, cfg_.tau_cap};
    }
    out.alpha[arm] = contact_[arm].update(t, arm_angles[arm]);
    out.send_alpha[arm] = true;
    if (contact_[arm].in_contact() && !contact_logged_[arm]) {
      contact_logged_[arm] = true;
      const Vec2& p0 = contact_[arm].contact_point();
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s hand on the wall at x %.4f z %.4f m (shoulder frame)",
                    arm == 0 ? "right" : "left", p0.x(), p0.y());
      events_.push_back({t, "contact", buf});
    }
  }
  return out;
}

}  // namespace wb::planner
