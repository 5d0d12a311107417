#include "wb/planner/arm_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "wb/planner/solver.hpp"

namespace wb::planner {

const char* reach_wall_name(ReachWall w) {
  return w == ReachWall::kStanding ? "standing" : "estimated";
}

bool reach_wall_from_name(const std::string& name, ReachWall* w) {
  if (name == "standing") *w = ReachWall::kStanding;
  else if (name == "estimated") *w = ReachWall::kEstimated;
  else return false;
  return true;
}

const char* stiffness_mode_name(StiffnessMode m) {
  return m == StiffnessMode::kPaper ? "paper" : "impact";
}

bool stiffness_mode_from_name(const std::string& name, StiffnessMode* m) {
  if (name == "paper") *m = StiffnessMode::kPaper;
  else if (name == "impact") *m = StiffnessMode::kImpact;
  else return false;
  return true;
}

ArmPlanner::ArmPlanner(const ArmPlannerConfig& cfg)
    : cfg_(cfg),
      trigger_(trigger_threshold(cfg.wall_distance, cfg.x_star, cfg.com_height), cfg.debounce_s) {
  const WallPlaneSpec wall{cfg.wall_distance, cfg.wall_mu, cfg.wall_yaw};
  for (int arm = 0; arm < 2; ++arm)
    faces_[arm] = sagittal_wall_line(wall, cfg.shoulder_y[arm], &standing_[arm]);
}

const ContactAlpha* ArmPlanner::contact(int arm) const {
  return contact_.empty() ? nullptr : &contact_.at(arm);
}

std::vector<PlannerEvent> ArmPlanner::take_events() {
  std::vector<PlannerEvent> e;
  e.swap(events_);
  return e;
}

std::vector<ArmPlanner::PlanRecord> ArmPlanner::take_plans() {
  std::vector<PlanRecord> p;
  p.swap(plan_log_);
  return p;
}

double ArmPlanner::reach_time(const Vec2& a, const Result& r) const {
  const double dq = (r.q_urdf - a).cwiseAbs().maxCoeff();
  return cfg_.reach_time_base + dq / cfg_.reach_speed;
}

Problem ArmPlanner::problem_for(const WallMotion& w, const Vec2& from_urdf) const {
  Problem p;
  p.has_approach = cfg_.approach_clear;
  p.approach_from = paper_from_urdf(from_urdf, p.urdf);
  // The line the hand's center must reach: the wall moved toward the shoulder by the sphere's
  // radius along its normal (x = mu z + rho has unit normal (1, -mu) / sqrt(1 + mu^2)), in the
  // arm's plane r / |n_2| for a wall turned away from it (sagittal_wall.hpp).
  p.rho = w.rho - cfg_.hand_radius / w.normal_in_plane * std::sqrt(1 + w.mu * w.mu);
  p.mu = w.mu;
  // eq. 15 for a forward reach: URDF shoulder pitch <= reach_shoulder_max (the map reverses the
  // sense: the paper's q1 lower bound)
  const Vec2 a_max(cfg_.reach_shoulder_max, 0.0);
  p.arm.q_min.x() = std::max(p.arm.q_min.x(), paper_from_urdf(a_max, p.urdf).x());
  p.k_cd = cfg_.k_cd;
  p.k_qf = Vec2::Constant(cfg_.k_qf);
  p.k_qi_max = Vec2::Constant(cfg_.k_qi_max);
  p.k_qi_min = Vec2::Constant(cfg_.k_qi_min);
  return p;
}

Result ArmPlanner::plan(int arm, const PlannerInput& in, WallMotion* used) const {
  SolveOptions o;
  o.method = cfg_.method;
  WallMotion now = standing_[arm];  // the wall as the robot knows it standing (rho = L, mu)
  const bool estimated = in.wall_estimated && cfg_.reach_wall == ReachWall::kEstimated;
  if (estimated) now = in.wall[arm];
  // The wall expected when the hand arrives: the reach time depends on the posture, which
  // depends on the wall; two rounds of that fixed point (the second moves the arrival by a few
  // ms at most: the trunk moves at under 1 m/s, the posture by under 0.1 rad per cm of wall).
  const Vec2& from = in.arm_angles[arm];
  WallMotion w = now;
  Result r = solve(problem_for(w, from), o);  // eq. 19
  if (cfg_.predict && estimated) {
    for (int round = 0; round < 2; ++round) {
      w = now.predicted(reach_time(from, r));
      r = solve(problem_for(w, from), o);
    }
  }
  *used = w;
  return r;
}

std::string ArmPlanner::describe(const Result& r) const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "method %s status %s%s: q [%.4f, %.4f] (URDF [%.4f, %.4f]) k_qi [%.2f, %.2f] "
                "cost %.4g, %.1f us",
                method_name(r.method), status_name(r.status), r.fallback ? " (fallback)" : "",
                r.q.x(), r.q.y(), r.q_urdf.x(), r.q_urdf.y(), r.k_qi.x(), r.k_qi.y(), r.cost,
                r.solve_time_us);
  return buf;
}

void ArmPlanner::start(double t, const PlannerInput& in) {
  AlphaParams ap;
  ap.alpha_min = cfg_.alpha_min;
  ContactParams cp = cfg_.contact;
  cp.hand_radius = cfg_.hand_radius;
  contact_.clear();
  for (int arm = 0; arm < 2; ++arm) {
    if (!faces_[arm]) {
      // no line to plan for: the arm stays at rest (update), its contact never starts
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "%s arm: the wall (yaw %.1f deg) does not face the arm's forward direction "
                    "(parallel to its sagittal plane or behind it), which the planar arm cannot "
                    "reach: it stays at rest",
                    arm == 0 ? "right" : "left", cfg_.wall_yaw * 180 / M_PI);
      events_.push_back({t, "optimization", buf, arm});
      contact_.emplace_back(coman_arm(), Mat2::Identity(), cfg_.k_cd, 1e3, 0.0, ap, cp);
      continue;
    }
    result_[arm] = plan(arm, in, &planned_wall_[arm]);
    first_[arm] = result_[arm];
    plans_[arm] = 1;
    next_replan_[arm] = t + cfg_.replan_period;
    char buf[400];
    std::snprintf(buf, sizeof buf, "%s arm, wall rho %.4f mu %.4f at arrival: %s",
                  arm == 0 ? "right" : "left", planned_wall_[arm].rho, planned_wall_[arm].mu,
                  describe(result_[arm]).c_str());
    events_.push_back({t, "optimization", buf, arm});
    plan_log_.push_back({t, arm, 0, reach_time(in.arm_angles[arm], result_[arm]),
                         planned_wall_[arm], result_[arm]});
    const Problem p = problem_for(planned_wall_[arm], in.arm_angles[arm]);
    ContactParams arm_cp = cp;
    arm_cp.normal_in_plane = standing_[arm].normal_in_plane;
    contact_.emplace_back(p.arm, result_[arm].k_c, cfg_.k_cd, standing_[arm].rho,
                          standing_[arm].mu, ap, arm_cp);
    contact_.back().set_target(result_[arm].hand, result_[arm].q_urdf);
  }
}

void ArmPlanner::replan(double t, int arm, const PlannerInput& in) {
  next_replan_[arm] = t + cfg_.replan_period;
  const Vec2 hand = forward_kinematics(coman_arm(), paper_from_urdf(in.arm_angles[arm])).hand;
  if ((hand - result_[arm].hand).norm() < cfg_.replan_freeze) return;  // nearly there
  WallMotion used;
  const Result r = plan(arm, in, &used);
  if (!r.feasible && result_[arm].feasible) return;  // keep a feasible plan over a worse one
  if ((r.q_urdf - result_[arm].q_urdf).cwiseAbs().maxCoeff() > cfg_.replan_max_jump) return;
  plan_log_.push_back({t, arm, plans_[arm], reach_time(in.arm_angles[arm], r), used, r});
  ++plans_[arm];
  result_[arm] = r;
  planned_wall_[arm] = used;
  contact_[arm].set_plan(r.k_c, r.hand, r.q_urdf);
}

PlannerOutput ArmPlanner::update(double t, double lean, const std::array<Vec2, 2>& arm_angles) {
  PlannerInput in;
  in.lean = lean;
  in.arm_angles = arm_angles;
  return update(t, in);
}

PlannerOutput ArmPlanner::update(double t, const PlannerInput& in) {
  PlannerOutput out;
  if (trigger_.update(t, in.lean)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "lean %.4f rad above theta_th %.4f rad (eq. 1) since %.3f s", in.lean,
                  trigger_.threshold(), trigger_.crossing_time());
    events_.push_back({t, "trigger", buf});
    if (cfg_.arms_enabled) start(t, in);
  }
  for (int arm = 0; arm < 2; ++arm) {
    auto& j = out.joint[arm];
    if (!trigger_.fired() || !cfg_.arms_enabled || contact_.empty() || !faces_[arm]) {
      for (int k = 0; k < 2; ++k) {
        j[k] = {cfg_.rest[k], cfg_.rest_k_qi, cfg_.damping_c, cfg_.tau_cap};
      }
      continue;
    }
    ContactAlpha& ca = contact_[arm];
    // a plan for the standing wall does not change while the hand travels (its problem is the
    // same); a plan for the estimated wall follows the trunk until the hand is on the wall
    if (cfg_.reach_wall == ReachWall::kEstimated && !ca.touched() && cfg_.replan_period > 0 &&
        t + 1e-9 >= next_replan_[arm])
      replan(t, arm, in);
    const Result& r = result_[arm];
    ArmMeasurement m;
    m.urdf_angles = in.arm_angles[arm];
    m.sample_t = in.arm_sample_t[arm];
    m.wall = in.wall_estimated ? &in.wall[arm] : nullptr;
    m.force_valid = in.hand_force_valid[arm];
    m.force_settled = in.hand_force_settled[arm];
    m.force = in.hand_force[arm];
    m.rest_offset = in.rest_offset[arm];
    out.alpha[arm] = ca.update(t, m);
    out.send_alpha[arm] = true;
    const std::vector<ContactChange> changes = ca.take_changes();
    for (const ContactChange& c : changes) {
      if (cfg_.stiffness_mode != StiffnessMode::kImpact) break;
      if (!c.on) {
        ca.set_desired(cfg_.k_cd);  // out of contact: the configured one again
        continue;
      }
      contact_c_[arm] = cfg_.damping_c;
      if (!in.impact_known) continue;
      ImpactParams ip = cfg_.impact;
      ip.c_free = cfg_.damping_c;
      const ImpactChoice ic = impact_choice(in.impact[arm], cfg_.k_cd, ip);
      if (!ic.valid) continue;
      ca.set_desired(ic.k_cd);
      contact_c_[arm] = ic.damping_c;
      char buf[320];
      std::snprintf(buf, sizeof buf,
                    "%s hand lands at %.2f m/s (shoulders), %.3f m left, %.1f kg at the hand: "
                    "K_stop %.0f N/m, K_Cd' [[%.0f, %.0f], [%.0f, %.0f]] N/m, c %.3f s",
                    arm == 0 ? "right" : "left", in.impact[arm].approach_speed,
                    in.impact[arm].clearance, ic.hand_mass, ic.k_stop, ic.k_cd(0, 0),
                    ic.k_cd(0, 1), ic.k_cd(1, 0), ic.k_cd(1, 1), ic.damping_c);
      events_.push_back({t, "impact", buf, arm, c.episode});
    }
    // d = c k_q (the paper: damping proportional to stiffness through one constant); the impact
    // mode takes each landing's constant while the hand is on the wall
    const double damping = ca.in_contact() && cfg_.stiffness_mode == StiffnessMode::kImpact
                               ? contact_c_[arm]
                               : cfg_.damping_c;
    for (int k = 0; k < 2; ++k) j[k] = {r.q_urdf[k], r.k_qi[k], damping, cfg_.tau_cap};
    for (const ContactChange& c : changes) {
      const char* side = arm == 0 ? "right" : "left";
      char buf[320];
      if (c.on && c.episode == 1) {
        const Vec2 miss = c.hand - r.hand;
        std::snprintf(buf, sizeof buf,
                      "%s hand on the wall at x %.4f z %.4f m (shoulder frame), %.1f mm from the "
                      "planned contact point (plan %d); the wall %.1f mm %s the estimate",
                      side, c.hand.x(), c.hand.y(), 1e3 * miss.norm(), plans_[arm],
                      1e3 * std::fabs(c.d), c.d < 0 ? "before" : "beyond");
        events_.push_back({t, "contact", buf, arm, c.episode});
      } else if (c.on) {
        std::snprintf(buf, sizeof buf,
                      "%s hand on the wall again (contact %d) at x %.4f z %.4f m (shoulder frame)",
                      side, c.episode, c.hand.x(), c.hand.y());
        events_.push_back({t, "contact", buf, arm, c.episode});
      } else {
        std::snprintf(buf, sizeof buf,
                      "%s hand off the wall (end of contact %d) at x %.4f z %.4f m, %.1f mm "
                      "from it: back to the planned stiffness",
                      side, c.episode, c.hand.x(), c.hand.y(), -1e3 * c.d);
        events_.push_back({t, "contact_lost", buf, arm, c.episode});
      }
    }
  }
  return out;
}

}  // namespace wb::planner
