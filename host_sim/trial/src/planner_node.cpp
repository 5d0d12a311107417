// planner_node.cpp - see planner_node.hpp.
#include "wb/trial/planner_node.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <wallbrace/alpha_t.hpp>
#include <wallbrace/arm_plan_t.hpp>
#include <wallbrace/planner_event_t.hpp>
#include <wallbrace/planner_status_t.hpp>
#include <wallbrace/robot_state_t.hpp>

#include "wb/planner/stiffness.hpp"
#include "wb/trial/cli.hpp"

namespace wb::trial {

namespace {

int64_t to_us(double t) { return std::llround(t * 1e6); }

// Node ids of an arm's joints: 0 right (1, 2), 1 left (3, 4); [0] shoulder pitch, [1] elbow.
int node_of(int arm, int joint) { return 1 + 2 * arm + joint; }

LeanEstimatorConfig lean_config(const PlannerNodeConfig& c) {
  LeanEstimatorConfig e;
  e.model_path = c.model_path;
  e.wall_distance = c.arm.wall_distance;
  e.wall_mu = c.arm.wall_mu;
  e.wall_yaw = c.arm.wall_yaw;
  e.com_height = c.arm.com_height;
  e.source = c.lean_source;
  return e;
}

bool same(const planner::JointCommandOut& a, const planner::JointCommandOut& b) {
  return a.q_d == b.q_d && a.k_qi == b.k_qi && a.c == b.c && a.tau_cap == b.tau_cap;
}

}  // namespace

PlannerNodeConfig believed(const PlannerNodeConfig& cfg) {
  PlannerNodeConfig b = cfg;
  b.arm.wall_distance += cfg.wall_belief_offset;
  b.wall_belief_offset = 0;
  return b;
}

PlannerNode::PlannerNode(const PlannerNodeConfig& cfg, wb_bus* robot, lcm::LCM* lcm,
                         RobotBusSync* sync, std::vector<int> nodes)
    : cfg_(believed(cfg)),
      master_(robot, nodes),
      planner_(cfg_.arm),
      lean_(lean_config(cfg_)),
      hand_force_(lean_.model()),
      lcm_(lcm),
      sync_(sync),
      nodes_(std::move(nodes)),
      status_(std::make_unique<wallbrace::planner_status_t>()) {
  if (!(cfg.setpoint_period > 0) || !(cfg.alpha_period > 0) || cfg.alpha_period > 0.005)
    throw std::invalid_argument("planner: setpoint period > 0 and alpha period in (0, 5 ms]");
  master_.set_rejoin(cfg.rejoin);
  *status_ = {};
  status_->state_seq = -1;
  status_->theta_th = planner_.threshold();
  for (int a = 0; a < 2; ++a) status_->alpha[a] = 1.0, status_->arm_usable[a] = true;
  for (int k = 0; k < 4; ++k) status_->board_missing[k] = true;
}

PlannerNode::~PlannerNode() = default;

void PlannerNode::event(double t, const std::string& kind, int arm, double value,
                        const std::string& detail) {
  if (kind == "master") rec_.master_events.push_back(detail);
  if (!lcm_ && !log_) return;
  wallbrace::planner_event_t m{};
  m.utime = to_us(t);
  m.seq = seq_event_++;
  m.kind = kind;
  m.arm = arm;
  m.value = value;
  m.detail = detail;
  sim::publish(lcm_, log_, cfg_.channels.event, m);
}

void PlannerNode::publish_plan(const planner::ArmPlanner::PlanRecord& p) {
  if (!lcm_ && !log_) return;
  const planner::ArmPlannerConfig& c = cfg_.arm;
  const planner::Result& r = p.result;
  wallbrace::arm_plan_t m{};
  m.utime = to_us(p.t);
  m.seq = seq_plan_++;
  m.arm = p.arm;
  m.index = p.index;
  m.rho = p.wall.rho;
  m.mu = p.wall.mu;
  m.arrival_s = p.arrival;
  m.hand_radius = c.hand_radius;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      m.k_cd[i][j] = c.k_cd(i, j);
      m.k_c[i][j] = r.k_c(i, j);
    }
    m.k_qf[i] = c.k_qf;
    m.k_qi_max[i] = c.k_qi_max;
    m.q[i] = r.q[i];
    m.q_urdf[i] = r.q_urdf[i];
    m.k_qi[i] = r.k_qi[i];
    m.k_q[i] = r.k_q[i];
    m.hand[i] = r.hand[i];
    m.elbow[i] = r.elbow[i];
  }
  const planner::ArmModel arm_model = planner::coman_arm();
  m.link_lengths[0] = arm_model.l1;
  m.link_lengths[1] = arm_model.l2;
  m.method = planner::method_name(r.method);
  m.norm = planner::norm_name(r.norm);
  m.status = planner::status_name(r.status);
  m.feasible = r.feasible;
  m.fallback = r.fallback;
  m.cost = r.cost;
  m.residual_wall = r.residuals.wall;
  m.residual_elbow = r.residuals.elbow;
  m.iterations = r.iterations;
  m.evaluations = r.evaluations;
  m.solve_time_us = r.solve_time_us;
  sim::publish(lcm_, log_, cfg_.channels.plan, m);
}

void PlannerNode::publish_alpha(double t, int arm, const planner::PlannerOutput& out,
                                const std::array<planner::Vec2, 2>& angles) {
  const planner::ContactAlpha* ca = planner_.contact(arm);
  if (!ca) return;
  if (ca->in_contact()) {
    const double a = out.alpha[arm];
    rec_.alpha_min[arm] = std::min(rec_.alpha_min[arm], a);
    rec_.alpha_max[arm] = std::max(rec_.alpha_max[arm], a);
    ++rec_.alpha_counts[arm][a <= cfg_.arm.alpha_min ? 0 : a >= 1 ? 2 : 1];
  }
  if (!lcm_ && !log_) return;
  wallbrace::alpha_t m{};
  m.utime = to_us(t);
  m.seq = seq_alpha_++;
  m.arm = arm;
  m.in_contact = ca->in_contact();
  m.episode = ca->episodes();
  m.alpha = out.alpha[arm];
  m.alpha_eq22 = ca->in_contact() ? ca->last().unclamped : 1.0;
  m.wall_gap = ca->wall_gap();
  m.force_valid = force_[arm].valid;
  m.force_settled =
      force_[arm].inertial_torque.cwiseAbs().maxCoeff() <= HandForceEstimator::kQuasiStaticTorque;
  for (int i = 0; i < 2; ++i) m.hand_force[i] = force_[arm].f[i];
  const planner::Vec2 fcs = ca->obtained() * ca->dp();  // eq. 20
  const planner::Vec2 fcd = ca->desired() * ca->dp();   // eq. 21
  for (int i = 0; i < 2; ++i) {
    m.dp[i] = ca->dp()[i];
    m.f_c_star[i] = fcs[i];
    m.f_cd[i] = fcd[i];
    m.hand[i] = ca->hand()[i];
    m.contact_point[i] = ca->contact_point()[i];
    m.reference[i] = ca->reference()[i];
    for (int j = 0; j < 2; ++j) m.k_cd[i][j] = ca->desired()(i, j);
    m.q[i] = angles[arm][i];
    m.k_q[i] = master_.telemetry(node_of(arm, i)).k_q;
  }
  sim::publish(lcm_, log_, cfg_.channels.alpha, m);
}

void PlannerNode::on_state(const wallbrace::robot_state_t& s) {
  const double t = static_cast<double>(s.utime) * 1e-6;
  // 1. what the boards said
  master_.poll(t);
  // 2. enable once
  if (!enabled_ && t + 1e-9 >= cfg_.enable_time) {
    master_.enable();
    enabled_ = true;
    next_setpoint_ = t;
  }
  // 3. the planner's cycle on measured inputs
  std::array<planner::Vec2, 2> angles;
  std::array<double, 2> sample_t{};
  for (int arm = 0; arm < 2; ++arm) {
    sample_t[arm] = t;
    for (int j = 0; j < 2; ++j) {
      const JointTelemetry& tl = master_.telemetry(node_of(arm, j));
      angles[arm][j] = tl.q;
      // the older of the two joints' last telemetry; a joint never heard from (its board
      // off or dead from the start): no measurement of the arm at all (NaN, ContactAlpha)
      if (tl.t < 0) sample_t[arm] = std::numeric_limits<double>::quiet_NaN();
      else if (!std::isnan(sample_t[arm])) sample_t[arm] = std::min(sample_t[arm], tl.t);
    }
  }
  // the robot's own estimate of its lean and of the wall (IMU, encoders, model)
  const LeanEstimate& est = lean_.update(s);
  planner::PlannerInput in;
  in.lean = est.theta;
  in.arm_angles = angles;
  in.arm_sample_t = sample_t;
  in.wall_estimated = true;
  in.wall = est.wall;
  // how a hand would land now (impact.hpp), from the same estimate
  in.impact_known = true;
  for (int arm = 0; arm < 2; ++arm) {
    planner::ImpactInput& im = in.impact[arm];
    im.approach_speed = est.approach_speed;
    im.shoulder_height = est.shoulder_height;
    im.hand_height = est.hand_height[arm];
    im.clearance = est.clearance;
    im.pivot_inertia = est.pivot_inertia;
    const double mu = est.wall[arm].mu;
    im.normal = planner::Vec2(-1, mu) / std::sqrt(1 + mu * mu);
  }
  // the wall's force on each hand from the boards' spring torques (the SEA as torque sensor)
  std::array<double, 4> tau_s{}, qd{}, tl_t{};
  for (int k = 0; k < 4; ++k) {
    const JointTelemetry& tl = master_.telemetry(k + 1);
    tau_s[k] = tl.tau_s;
    qd[k] = tl.q_dot;
    tl_t[k] = tl.t;
  }
  // the wall's force acts on the hand sphere where it touches: its radius along the normal
  std::array<Eigen::Vector2d, 2> touch;
  for (int arm = 0; arm < 2; ++arm) {
    // (in the arm's plane: the radius along the plane's normal projected on it, r n_2)
    const double mu = est.wall[arm].mu;
    touch[arm] = cfg_.arm.hand_radius * est.wall[arm].normal_in_plane *
                 Eigen::Vector2d(1, -mu) / std::sqrt(1 + mu * mu);
  }
  force_ = hand_force_.estimate(lean_.link_poses(), lean_.torso_rotation(), tau_s, qd, tl_t,
                               est.shoulder_acceleration, touch);
  for (int arm = 0; arm < 2; ++arm) {
    // the contact rules take the force only where the quasi-static balance holds: not in an
    // impact, whose accelerations the 5 ms telemetry does not resolve (hand_force.hpp)
    in.hand_force_valid[arm] = force_[arm].valid;
    in.hand_force_settled[arm] =
        force_[arm].inertial_torque.cwiseAbs().maxCoeff() <= HandForceEstimator::kQuasiStaticTorque;
    in.hand_force[arm] = force_[arm].f;
    for (int j = 0; j < 2; ++j) {
      // the impedance holds the weight at an offset tau_g / k_q from its setpoint (eq. 17's
      // stiffness in force, as the board reports it after eq. 24)
      const double k_q = std::max(master_.telemetry(node_of(arm, j)).k_q, 1.0);
      in.rest_offset[arm][j] = force_[arm].gravity_torque(j) / k_q;
    }
  }
  rec_.max_lean = std::max(rec_.max_lean, est.theta);
  const planner::PlannerOutput out = planner_.update(t, in);
  for (const planner::PlannerEvent& e : planner_.take_events()) {
    const int arm = e.arm;
    double value = 0;
    if (e.kind == "trigger") {
      rec_.trigger_time = e.t;
      value = est.theta;
    } else if (e.kind == "contact" || e.kind == "contact_lost") {
      value = e.episode;
      rec_.contact_changes[arm].push_back({e.t, e.kind == "contact"});
      if (e.kind == "contact" && e.episode == 1) {
        rec_.contact_time[arm] = e.t;
        rec_.final_plan[arm] = planner_.optimization(arm);
        rec_.plans[arm] = planner_.plans(arm);
      }
    } else if (e.kind == "optimization") {
      value = e.t;
      rec_.optimized = true;
      if (arm == 0) rec_.result = planner_.first_optimization(0);
      if (planner_.first_optimization(arm).fallback)
        event(e.t, "fallback", arm, 0, planner_.first_optimization(arm).message);
    }
    event(e.t, e.kind, arm, value, e.detail);
  }
  for (const planner::ArmPlanner::PlanRecord& p : planner_.take_plans()) publish_plan(p);
  // 4. commands
  if (enabled_) {
    bool changed = false;
    for (int arm = 0; arm < 2; ++arm)
      for (int j = 0; j < 2; ++j) changed |= !same(out.joint[arm][j], last_cmd_[arm][j]);
    if (changed || t + 1e-9 >= next_setpoint_) {
      for (int arm = 0; arm < 2; ++arm) {
        for (int j = 0; j < 2; ++j) {
          const int node = node_of(arm, j);
          if (std::find(nodes_.begin(), nodes_.end(), node) == nodes_.end()) continue;
          const planner::JointCommandOut& c = out.joint[arm][j];
          JointSetpoint sp;
          sp.q_d = c.q_d;
          sp.k_qi = c.k_qi;
          sp.c = c.c;
          sp.tau_cap = c.tau_cap;
          master_.send_setpoint(node, sp);
        }
      }
      last_cmd_ = out.joint;
      while (next_setpoint_ <= t + 1e-9) next_setpoint_ += cfg_.setpoint_period;
    }
    if (t + 1e-9 >= next_alpha_) {
      for (int arm = 0; arm < 2; ++arm)
        if (out.send_alpha[arm]) master_.send_alpha(arm, out.alpha[arm]);
      while (next_alpha_ <= t + 1e-9) next_alpha_ += cfg_.alpha_period;
    }
  }
  if (planner_.triggered())
    for (int arm = 0; arm < 2; ++arm) publish_alpha(t, arm, out, angles);
  // 5. every board has this cycle's frames before its next tick
  if (sync_) sync_->sync();
  for (const MasterEvent& e : master_.take_events()) event(e.t, "master", -1, 0, e.what);
  // 6. status (the lockstep answer)
  wallbrace::planner_status_t& st = *status_;
  st.utime = s.utime;
  st.state_seq = s.seq;
  st.triggered = planner_.triggered();
  st.lean = est.theta;
  st.lean_travel = est.travel;
  st.capture_point = est.capture_point;
  for (int i = 0; i < 3; ++i) st.com_estimate[i] = est.com[i];
  st.torso_pitch = est.torso_pitch;
  st.pelvis_pitch = s.pelvis_pitch;
  for (int a = 0; a < 2; ++a) st.wall_rho[a] = est.wall[a].rho;
  for (int arm = 0; arm < 2; ++arm) {
    st.arm_usable[arm] = master_.arm_usable(arm);
    const planner::ContactAlpha* ca = planner_.contact(arm);
    st.arm_contact[arm] = ca && ca->in_contact();
    st.alpha[arm] = out.alpha[arm];
  }
  for (int k = 0; k < 4; ++k) {
    const BoardHealth& h = master_.health(k + 1);
    st.board_state[k] = h.state;
    st.board_missing[k] = h.missing;
    st.board_rejected[k] = h.rejected;
    st.board_faults[k] = h.faults;
  }
  st.frames_sent = static_cast<int64_t>(master_.frames_sent());
  st.frames_received = static_cast<int64_t>(master_.frames_received());
  st.decode_errors = static_cast<int64_t>(master_.decode_errors());
  publish_status();
}

void PlannerNode::publish_status() {
  if (!lcm_ && !log_) return;
  status_->seq = seq_status_++;
  sim::publish(lcm_, log_, cfg_.channels.status, *status_);
}

// ---- options shared by wb-sim and wb-planner -------------------------------------------------

std::string kcd_problem(const planner::Mat2& k) {
  if (!k.allFinite()) return "an entry is not finite";
  const double scale = std::max(k.cwiseAbs().maxCoeff(), 1.0);
  if (std::fabs(k(0, 1) - k(1, 0)) > 1e-9 * scale)
    return "not symmetric (" + number_text(k(0, 1)) + " != " + number_text(k(1, 0)) +
           "): a stiffness matrix is";
  const double det = k(0, 0) * k(1, 1) - k(0, 1) * k(1, 0);
  const double tr = k(0, 0) + k(1, 1);
  if (!std::isfinite(det) || !std::isfinite(tr) || !std::isfinite(k.squaredNorm()))
    return "the entries are too large: the determinant k11 k22 - k12 k21 (or the squared norm) "
           "overflows and the derived compliance K_Cd^-1 is not finite";
  if (!(k(0, 0) > 0 && det > 0)) return "not positive definite";
  const planner::Mat2 c = k.inverse();
  const double root = std::sqrt(tr + 2 * std::sqrt(det));  // spd_sqrt's normalizer
  if (!c.allFinite() || !(c.trace() > 0) || !std::isfinite(2.0 / c.trace()) ||
      !(root > 0) || !std::isfinite(root))
    return "the derived compliance K_Cd^-1 is not finite (entries too large or too small)";
  return "";
}

void check_planner_config(const PlannerNodeConfig& given) {
  if (!(std::fabs(given.wall_belief_offset) <= 0.2))
    throw std::invalid_argument("--wall-belief-offset: " + number_text(given.wall_belief_offset) +
                                " m is out of range; expected a number in [-0.2, 0.2]");
  const PlannerNodeConfig cfg = believed(given);
  const planner::ArmPlannerConfig& a = cfg.arm;
  if (!(a.wall_distance >= 0.05))
    throw std::invalid_argument("--wall-belief-offset: the believed wall distance L + offset = " +
                                number_text(a.wall_distance) + " m must be >= 0.05 m");
  if (!(a.com_height > 0))
    throw std::invalid_argument("--com-height: h = " + number_text(a.com_height) +
                                " must be > 0 (eq. 1)");
  if (!(a.x_star < a.wall_distance))
    throw std::invalid_argument("--x-star: x* = " + number_text(a.x_star) +
                                " m must be less than the " +
                                (given.wall_belief_offset != 0 ? "believed " : "") +
                                "wall distance L = " +
                                // to the nanometre: 0.3 - 0.16 is 0.13999999999999999 in binary
                                number_text(std::round(a.wall_distance * 1e9) / 1e9) +
                                " m (eq. 1: theta_th = "
                                "atan((L - x*) / h))");
  if (!(a.debounce_s >= 0))
    throw std::invalid_argument("--debounce: must be >= 0");
  const std::string k = kcd_problem(a.k_cd);
  if (!k.empty()) throw std::invalid_argument("--kcd: " + k);
  if (!(a.k_qi_min > 0 && a.k_qi_min <= a.k_qi_max))  // the solver's rule (eq. 18)
    throw std::invalid_argument("--k-qi-min: must be > 0 and at most --k-qi-max (" +
                                number_text(a.k_qi_max) + ")");
  if (!(a.k_qf > 0)) throw std::invalid_argument("--k-qf: must be > 0");
  if (!(cfg.setpoint_period > 0) || !(cfg.alpha_period > 0) || cfg.alpha_period > 0.005)
    throw std::invalid_argument("--alpha-rate: the alpha period must be in (0, 5 ms]");
  planner::ArmPlanner probe(a);  // whatever else the planner's own constructor refuses
}

void add_planner_options(CLI::App& app, PlannerNodeConfig* cfg) {
  planner::ArmPlannerConfig& a = cfg->arm;
  const std::string g = "planner (eq. 1, eq. 19, eq. 20-23)";
  add_number(app, "--x-star", &a.x_star, "x* of eq. 1 [m]")->group(g);
  add_number(app, "--com-height", &a.com_height, "h of eq. 1 [m]")->group(g);
  add_number(app, "--debounce", &a.debounce_s,
             "the lean must stay above theta_th this long [s]")->group(g);
  app.add_option_function<std::string>(
         "--kcd",
         [&a](const std::string& v) {
           std::vector<double> k;
           std::string why;
           if (!parse_number_list(v, &k, &why)) throw CLI::ValidationError("--kcd", why);
           if (k.size() != 4)
             throw CLI::ValidationError("--kcd", "expected k11,k12,k21,k22, got '" + v + "'");
           a.k_cd << k[0], k[1], k[2], k[3];
           const std::string bad = kcd_problem(a.k_cd);
           if (!bad.empty()) throw CLI::ValidationError("--kcd", bad);
         },
         "desired Cartesian stiffness [N/m]")
      ->type_name("K11,K12,K21,K22")
      ->default_str("2000,0,0,10000")
      ->group(g);
  add_number(app, "--k-qf", &a.k_qf, "passive spring [Nm/rad]")->group(g);
  add_number(app, "--k-qi-max", &a.k_qi_max, "eq. 18 bound [Nm/rad]")->group(g);
  add_number(app, "--k-qi-min", &a.k_qi_min, "eq. 18 lower bound [Nm/rad]")->group(g);
  add_number(app, "--damping-c", &a.damping_c, "d = c k_q [s]")->group(g);
  app.add_option_function<std::string>(
         "--stiffness-mode",
         [&a](const std::string& v) { planner::stiffness_mode_from_name(v, &a.stiffness_mode); },
         "the desired stiffness and damping in contact: paper (K_Cd as given, d = c k_q) or "
         "impact (K_Cd raised and c chosen per landing from the measured approach)")
      ->check(CLI::IsMember({"paper", "impact"}))
      ->default_str(planner::stiffness_mode_name(a.stiffness_mode))
      ->group(g);
  add_number(app, "--tau-cap", &a.tau_cap, "setpoint torque cap [Nm]")
      ->check(number_in(0, 1000))
      ->group(g);
  add_number(app, "--rest-stiffness", &a.rest_k_qi,
             "k_qi of the hanging arms before the trigger [Nm/rad]")
      ->check(number_in(0, 1000))
      ->group(g);
  app.add_option_function<std::string>(
         "--method",
         [&a](const std::string& v) {
           if (!planner::method_from_name(v, &a.method) || a.method == planner::Method::kReference)
             throw CLI::ValidationError("--method", "'" + v + "' is not default or paper");
         },
         "the eq. 19 optimizer")
      ->type_name("default|paper")
      ->default_str(planner::method_name(a.method))
      ->group(g);
  add_number(app, "--alpha-min", &a.alpha_min, "lower bound of alpha")
      ->check(number_in(0, 1, true))
      ->group(g);
  add_number(app, "--alpha-rate", [cfg](double hz) { cfg->alpha_period = 1.0 / hz; },
             "alpha frames per second [Hz]")
      ->check(number_in(200, 1000))
      ->default_str(number_text(1.0 / cfg->alpha_period))
      ->group(g);
  app.add_option_function<std::string>(
         "--arms", [&a](const std::string& v) { a.arms_enabled = v == "on"; },
         "off: the stabilizer-only control, arms stay down")
      ->check(CLI::IsMember({"on", "off"}))
      ->default_str(a.arms_enabled ? "on" : "off")
      ->group(g);
  app.add_option_function<std::string>(
         "--lean-source",
         [cfg](const std::string& v) { lean_source_from_name(v, &cfg->lean_source); },
         "x of eq. 1: the shoulders' capture-point travel, the CoM's capture point, or the CoM")
      ->check(CLI::IsMember({"shoulder_capture", "capture_point", "com"}))
      ->default_str(lean_source_name(cfg->lean_source))
      ->group(g);
  app.add_option_function<std::string>(
         "--reach-wall",
         [&a](const std::string& v) { planner::reach_wall_from_name(v, &a.reach_wall); },
         "the wall eq. 19 is solved for: standing (as the robot knows it standing, rho = L: the "
         "paper's) or estimated (where the falling robot will meet it, --predict)")
      ->check(CLI::IsMember({"standing", "estimated"}))
      ->default_str(planner::reach_wall_name(a.reach_wall))
      ->group(g);
  add_number(app, "--wall-belief-offset", &cfg->wall_belief_offset,
             "the robot believes the wall at L + this [m] (the paper: known to a few cm)")
      ->group(g);
  app.add_option_function<std::string>(
         "--dp-reference",
         [&a](const std::string& v) {
           planner::dp_reference_from_name(v.c_str(), &a.contact.dp_from);
         },
         "dp of eq. 20 from the plan's hand position (the impedance's equilibrium) or from the "
         "hand at contact")
      ->check(CLI::IsMember({"plan", "contact"}))
      ->default_str(planner::dp_reference_name(a.contact.dp_from))
      ->group(g);
  app.add_option_function<std::string>(
         "--predict", [&a](const std::string& v) { a.predict = v == "on"; },
         "--reach-wall estimated: plan for the wall where it will be when the hand arrives")
      ->check(CLI::IsMember({"on", "off"}))
      ->default_str(a.predict ? "on" : "off")
      ->group(g);
  add_number(app, "--replan-period", &a.replan_period,
             "re-plan while reaching this often, 0 = once at the trigger [s]")
      ->check(number_in(0, 0.1))
      ->group(g);
  app.add_option_function<std::string>(
         "--rejoin", [cfg](const std::string& v) { cfg->rejoin = v == "on"; },
         "a board that restarts rejoins through the enable sequence (CLEAR_FAULT its arm's SAFE "
         "boards, ENABLE its DISABLED ones); off: its arm stays out")
      ->check(CLI::IsMember({"on", "off"}))
      ->default_str(cfg->rejoin ? "on" : "off")
      ->group(g);
  app.add_option_function<std::string>(
         "--approach-clear", [&a](const std::string& v) { a.approach_clear = v == "on"; },
         "only postures reached without touching the wall on the way")
      ->check(CLI::IsMember({"on", "off"}))
      ->default_str(a.approach_clear ? "on" : "off")
      ->group(g);
}

}  // namespace wb::trial
