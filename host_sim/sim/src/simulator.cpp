// simulator.cpp - one step: drives (stabilizer, holds, SEA springs), pushes, contacts, ODE.
#include "wb/sim/simulator.hpp"

#include <cmath>
#include <mutex>
#include <stdexcept>

#include "wb/sim/implicit_drive.hpp"
#include "wb/sim/ode_robot.hpp"
#include "wb/sim/push.hpp"
#include "wb/sim/robot_shapes.hpp"
#include "wb/sim/sea.hpp"
#include "wb/sim/tree_step.hpp"
#include "wb/sim/urdf_model.hpp"

#ifndef WB_SIM_DEFAULT_MODEL
#error "WB_SIM_DEFAULT_MODEL must name the packaged URDF"
#endif

namespace wb::sim {

namespace {

constexpr const char* kNodeJoint[kNumNodes] = {"RShSag", "RElbj", "LShSag", "LElbj"};

// URDF links whose origins are the stick-figure points (stick_point_names(), same order):
// a link's origin is its parent joint's centre.
constexpr const char* kStickLinks[] = {
    "r_sole", "RFoot", "RLowLeg", "RThighUpLeg", "RShp", "RElb", "r_wrist",
    "l_sole", "LFoot", "LLowLeg", "LThighUpLeg", "LShp", "LElb", "l_wrist",
    "Waist", "DWYTorso"};

// A link with a body of its own, or a fixed frame merged into one, as a point holder.
Frame link_frame(const RobotModel& m, const std::string& link) {
    const int b = m.body_index(link);
    if (b >= 0) return Frame{link, b, Eigen::Isometry3d::Identity()};
    return m.frame(link);
}

// ODE's global state: initialised once per process and left up (dCloseODE at exit would race
// with any Simulator still alive in a static).
void init_ode_once() {
    static std::once_flag f;
    std::call_once(f, [] { dInitODE2(0); });
}

std::vector<double> initial_posture(const RobotModel& m, const PostureConfig& p) {
    std::vector<double> q(m.joints().size(), 0.0);
    auto set = [&](const char* name, double v) {
        const int j = m.joint_index(name);
        if (j < 0) throw std::runtime_error(std::string("posture: no joint ") + name);
        q[j] = v;
    };
    for (const char* s : {"R", "L"}) {
        const std::string side(s);
        set((side + "HipSag").c_str(), p.hip_pitch);
        set((side + "KneeSag").c_str(), p.knee);
        set((side + "AnkSag").c_str(), p.ankle_pitch);
        set((side + "ShSag").c_str(), p.shoulder_pitch);
        set((side + "ShYaw").c_str(), p.shoulder_yaw);
        set((side + "Elbj").c_str(), p.elbow);
    }
    // Shoulder roll mirrors: the right arm's abduction is negative (limits -2.09..0.31).
    set("RShLat", -p.shoulder_roll);
    set("LShLat", p.shoulder_roll);
    return q;
}

}  // namespace

std::string default_model_path() { return WB_SIM_DEFAULT_MODEL; }

const char* node_joint_name(int node) {
    return node >= 1 && node <= kNumNodes ? kNodeJoint[node - 1] : nullptr;
}

struct Simulator::Impl {
    ScenarioConfig cfg;
    RobotModel model;
    std::vector<std::string> names;
    std::vector<double> q0;
    dWorldID world = nullptr;
    std::unique_ptr<OdeRobot> robot;
    std::unique_ptr<ContactModel> contacts;
    std::unique_ptr<Stabilizer> stab;
    std::vector<SeaActuator> sea;
    std::array<int, kNumNodes> node_joint{};
    std::vector<int> hold_joints;   // shoulder roll/yaw
    int waist = -1, torso = -1;
    dJointID base_fix = nullptr;
    Eigen::Vector3d shoulder0;
    std::array<int, 2> shoulder_joint{};
    Frame wrist[2];
    std::vector<Frame> stick;  // stick_point_names() order
    ContactForces forces;
    FallDetector fall;
    std::vector<PushEvent> events;
    std::array<int, kNumNodes> board_state{-1, -1, -1, -1};
    uint64_t n = 0;
    // Drives whose force bound is left off this step (SolverConfig::lazy_drive_bounds).
    struct Bound {
        int joint;
        double fmax;
    };
    std::vector<Bound> lazy;
    uint64_t bound_redos = 0;
    uint64_t lcp_solves = 0;        // dWorldStep calls or TreeStep solves
    std::unique_ptr<TreeStep> tree;  // Stepper::Tree

    bool lazy_bounds() const {
        return cfg.solver.lazy_drive_bounds && cfg.solver.stepper != Stepper::Quick;
    }
    // TreeStep takes the step unless a test hook added a fixed joint (block_node, fixed_base):
    // then dWorldStep does (tree_step.hpp).
    bool use_tree() const { return tree && !robot->has_blocks(); }
    void world_step();
    void tree_step();
    bool drives_beyond() const;

    double t() const { return static_cast<double>(n) * cfg.step; }
    ImuReading imu() const;
    void drive_joints();
    void apply_pushes();
};

ImuReading Simulator::Impl::imu() const {
    ImuReading r;
    dBodyID b = robot->body(waist);
    const Eigen::Isometry3d pose = robot->link_pose(waist);
    r.attitude = Eigen::Quaterniond(pose.linear());
    const dReal* w = dBodyGetAngularVel(b);
    r.gyro = pose.linear().transpose() * Eigen::Vector3d(w[0], w[1], w[2]);
    return r;
}

void Simulator::Impl::drive_joints() {
    const double h = cfg.step;
    const auto& js = model.joints();
    auto damping = [&](int j) { return cfg.servo.urdf_damping ? js[j].damping : 0.0; };
    const bool lazy_on = lazy_bounds();
    lazy.clear();
    auto servo = [&](int j, double target, double kp, double kd) {
        const MotorRow r = implicit_spring_row(kp, kd, damping(j), target, 0.0, robot->q(j), h);
        double fmax = js[j].effort > 0 ? js[j].effort : dInfinity;
        if (lazy_on && std::isfinite(fmax) && !robot->rigid(j)) {
            lazy.push_back({j, fmax});
            fmax = dInfinity;
        }
        robot->set_drive(j, r.vel, r.cfm, fmax);
    };
    std::vector<double> qv(js.size()), qdv(js.size());
    for (size_t j = 0; j < js.size(); ++j) {
        qv[j] = robot->q(static_cast<int>(j));
        qdv[j] = robot->qd(static_cast<int>(j));
    }
    stab->update(imu(), qv, qdv);
    for (size_t i = 0; i < stab->joints().size(); ++i) {
        const int j = stab->joints()[i];
        if (!robot->rigid(j))
            servo(j, stab->setpoints()[i], cfg.servo.leg_stiffness, cfg.servo.leg_damping);
    }
    for (int j : hold_joints)
        servo(j, q0[j], cfg.servo.arm_hold_stiffness, cfg.servo.arm_hold_damping);
    for (int k = 0; k < kNumNodes; ++k) {
        const int j = node_joint[k];
        const MotorRow r = sea[k].advance(qv[j], qdv[j], h, damping(j));
        // The spring is a spring: no force bound on its row.
        robot->set_drive(j, r.vel, r.cfm, dInfinity);
    }
}

void Simulator::Impl::world_step() {
    // The step is solved again, from the saved bodies, while (a) a leg/waist drive solved without
    // its force bound ended beyond it (SolverConfig::lazy_drive_bounds), or (b) a contact's
    // friction lies outside its pyramid or short of it while sliding (contact.hpp: the friction
    // bounds' fixed point). Both keep the same physics as one exact solve of the bounded problem.
    constexpr int kMaxSolves = kMaxFrictionSolves;
    robot->save_state();
    bool bounded = lazy.empty();
    for (int solve = 1;; ++solve) {
        dWorldStep(world, cfg.step);
        ++lcp_solves;
        const bool beyond = !bounded && drives_beyond();
        const bool friction_ok = contacts->friction_converged();
        if ((!beyond && friction_ok) || solve == kMaxSolves) break;  // a violation left is
                                                                     // counted in forces()
        robot->restore_state();
        if (beyond) {
            ++bound_redos;
            for (const Bound& b : lazy) robot->set_drive_bound(b.joint, b.fmax);
            bounded = true;
        }
        if (!friction_ok) contacts->use_solved_normals();
    }
    // The fixed point stopped at its cap with a point outside its pyramid: bounds the last
    // solve's normal forces carry (ContactModel::lower_to_admissible, contact.cpp for why).
    contacts->lower_to_admissible([&] {
        robot->restore_state();
        dWorldStep(world, cfg.step);
        ++lcp_solves;
    });
}

bool Simulator::Impl::drives_beyond() const {
    bool beyond = false;
    for (const Bound& b : lazy) {
        // drive_torque() projects on the hinge axis at the end of the step, the row acted
        // along the axis at its start: a relative difference of order (rotation per
        // step)^2, so "at the bound" is taken 1e-6 early and such a step is redone.
        beyond = beyond || std::fabs(robot->drive_torque(b.joint)) > b.fmax * (1 - 1e-6);
    }
    return beyond;
}

void Simulator::Impl::tree_step() {
    // The same loop as world_step (same checks, same fixed point), but a redo for friction only
    // re-solves TreeStep's small LCP; a drive beyond its bound re-forms the step with the bounds.
    constexpr int kMaxSolves = kMaxFrictionSolves;
    bool bounded = lazy.empty();
    tree->begin(cfg.step);
    for (int solve = 1;; ++solve) {
        tree->solve();
        ++lcp_solves;
        const bool beyond = !bounded && drives_beyond();
        const bool friction_ok = contacts->friction_converged();
        if ((!beyond && friction_ok) || solve == kMaxSolves) break;
        if (!friction_ok) contacts->use_solved_normals();
        if (beyond) {
            ++bound_redos;
            for (const Bound& b : lazy) robot->set_drive_bound(b.joint, b.fmax);
            bounded = true;
            tree->begin(cfg.step);
        } else {
            tree->update_friction_bounds();
        }
    }
    contacts->lower_to_admissible([&] {
        tree->update_friction_bounds();
        tree->solve();
        ++lcp_solves;
    });
    tree->finish();
}

void Simulator::Impl::apply_pushes() {
    events.clear();
    // prev is the previous step's own time, (n - 1) h, not now - h: the two differ in the last
    // bit (0.011 - 0.001 < 0.010), which made a push starting at 0.01 s "start" twice.
    const double now = t(), prev = static_cast<double>(n > 0 ? n - 1 : 0) * cfg.step;
    for (size_t i = 0; i < cfg.pushes.size(); ++i) {
        const PushConfig& p = cfg.pushes[i];
        const bool on = push_active(p, now), was = n > 0 && push_active(p, prev);
        if (on != was) events.push_back({now, static_cast<int>(i), on});
        if (!on) continue;
        const Eigen::Vector3d f = push_force(p, now);
        dBodyID b = robot->body(torso);
        auto at = [&](const Eigen::Vector3d& force, const Eigen::Vector3d& x) {
            dBodyAddForceAtPos(b, force.x(), force.y(), force.z(), x.x(), x.y(), x.z());
        };
        const Eigen::Vector3d rs = robot->joint_anchor(shoulder_joint[0]);
        const Eigen::Vector3d ls = robot->joint_anchor(shoulder_joint[1]);
        switch (p.point) {
            case PushPoint::BothShoulders: at(0.5 * f, rs); at(0.5 * f, ls); break;
            case PushPoint::RightShoulder: at(f, rs); break;
            case PushPoint::LeftShoulder: at(f, ls); break;
            case PushPoint::Trunk: at(f, robot->point(torso, {-0.015, 0, 0.09})); break;
        }
    }
}

Simulator::Simulator(const ScenarioConfig& config) : p_(std::make_unique<Impl>()) {
    init_ode_once();
    Impl& s = *p_;
    s.cfg = config;
    if (s.cfg.model_path.empty()) s.cfg.model_path = WB_SIM_DEFAULT_MODEL;
    if (!(s.cfg.step > 0)) throw std::invalid_argument("step must be > 0");
    s.model = RobotModel::load(s.cfg.model_path);
    for (const Joint& j : s.model.joints()) s.names.push_back(j.name);
    s.q0 = initial_posture(s.model, s.cfg.posture);
    s.waist = s.model.body_index("Waist");
    s.torso = s.model.body_index("DWYTorso");
    if (s.waist != 0 || s.torso < 0) throw std::runtime_error("model: Waist must be the root");

    // Soles on the floor (z = 0) at the initial posture: root height from the sole frame.
    const std::vector<Eigen::Isometry3d> fk =
        s.model.forward_kinematics(s.q0, Eigen::Isometry3d::Identity());
    const Frame& sole = s.model.frame("l_sole");
    Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
    root.translation().z() = -(fk[sole.body] * sole.pose).translation().z();

    // Rigid held joints (SolverConfig::rigid_joints): only joints whose setpoint is constant.
    s.stab = std::make_unique<Stabilizer>(s.cfg.stabilizer, s.model, s.cfg.posture, s.cfg.step);
    std::vector<bool> rigid(s.model.joints().size(), false);
    for (const std::string& name : s.cfg.solver.rigid_joints) {
        const int j = s.model.joint_index(name);
        if (j < 0) throw std::invalid_argument("solver.rigid_joints: no joint " + name);
        bool node = false;
        for (const char* nj : kNodeJoint) node = node || name == nj;
        if (node || s.stab->adjusts(j))
            throw std::invalid_argument("solver.rigid_joints: " + name +
                                        " is driven (SEA node or stabilizer), it cannot be rigid");
        rigid[j] = true;
    }
    check_walls(s.cfg);
    if (s.cfg.solver.quick_iterations < 1)
        throw std::invalid_argument("solver.quick_iterations must be >= 1");

    s.world = dWorldCreate();
    dWorldSetQuickStepNumIterations(s.world, s.cfg.solver.quick_iterations);
    dWorldSetQuickStepW(s.world, s.cfg.solver.quick_sor);
    dWorldSetGravity(s.world, 0, 0, -s.cfg.gravity);
    dWorldSetAutoDisableFlag(s.world, 0);
    s.robot = std::make_unique<OdeRobot>(s.world, s.model, s.q0, root, s.cfg.servo, s.cfg.step,
                                         rigid);
    if (s.cfg.fixed_base) {
        s.base_fix = dJointCreateFixed(s.world, 0);
        dJointAttach(s.base_fix, s.robot->body(s.waist), nullptr);
        dJointSetFixed(s.base_fix);
    }

    s.shoulder_joint = {s.model.joint_index("RShSag"), s.model.joint_index("LShSag")};
    s.shoulder0 = 0.5 * (s.robot->joint_anchor(s.shoulder_joint[0]) +
                         s.robot->joint_anchor(s.shoulder_joint[1]));
    s.contacts = std::make_unique<ContactModel>(s.world, s.cfg.contact, scenario_walls(s.cfg),
                                                s.shoulder0, s.cfg.step);
    add_coman_shapes(*s.contacts, *s.robot);
    try {
        s.contacts->check_clear_of_walls();  // a wall through the initial stance: config error
    } catch (...) {
        // ~Simulator does not run for a constructor that throws: free what ODE holds here.
        s.contacts.reset();
        s.robot.reset();
        if (s.base_fix) dJointDestroy(s.base_fix);
        dWorldDestroy(s.world);
        throw;
    }
    s.wrist[0] = s.model.frame("r_wrist");
    s.wrist[1] = s.model.frame("l_wrist");
    for (const char* link : kStickLinks) s.stick.push_back(link_frame(s.model, link));

    for (int k = 0; k < kNumNodes; ++k) {
        s.node_joint[k] = s.model.joint_index(kNodeJoint[k]);
        if (s.node_joint[k] < 0) throw std::runtime_error("model lacks SEA joints");
        s.sea.emplace_back(s.cfg.sea, s.q0[s.node_joint[k]]);
    }
    for (const char* j : {"RShLat", "RShYaw", "LShLat", "LShYaw"}) {
        const int k = s.model.joint_index(j);
        if (!s.robot->rigid(k)) s.hold_joints.push_back(k);
    }
    if (s.cfg.solver.stepper == Stepper::Tree && !s.cfg.fixed_base)
        s.tree = std::make_unique<TreeStep>(s.world, *s.robot, *s.contacts);
}

Simulator::~Simulator() {
    if (!p_) return;
    p_->tree.reset();
    p_->contacts.reset();
    p_->robot.reset();
    if (p_->base_fix) dJointDestroy(p_->base_fix);
    dWorldDestroy(p_->world);
}

void Simulator::set_motor_torque(int node, double tau) {
    if (node < 1 || node > kNumNodes) throw std::out_of_range("node id");
    p_->sea[node - 1].command(tau);
}

void Simulator::set_board_state(int node, int state) {
    if (node < 1 || node > kNumNodes) throw std::out_of_range("node id");
    p_->board_state[node - 1] = state;
}

void Simulator::step() {
    Impl& s = *p_;
    s.drive_joints();
    ++s.n;
    s.apply_pushes();   // events and forces stamped with the end-of-step time
    const bool tree = s.use_tree();
    s.contacts->set_ode_joints(!tree);
    s.contacts->collide();
    if (tree)
        s.tree_step();
    else if (s.cfg.solver.stepper != Stepper::Quick)
        s.world_step();
    else {
        // QuickStep reorders its rows with ODE's one global dRand: seed it from (seed, step) so
        // a step's result never depends on what else ran in the process before.
        dRandSetSeed(static_cast<unsigned long>(s.cfg.seed * 0x9E3779B97F4A7C15ull + s.n));
        dWorldQuickStep(s.world, s.cfg.step);
    }
    s.robot->sync();
    s.forces = s.contacts->forces();
    const Eigen::Isometry3d pelvis = s.robot->link_pose(s.waist);
    const Eigen::Matrix3d torso = s.robot->link_pose(s.torso).linear();
    s.fall.update(s.t(), body_pitch(pelvis.linear()), body_roll(pelvis.linear()),
                  body_pitch(torso), body_roll(torso), pelvis.translation().z(), s.forces);
}

SimState Simulator::sense() const {
    SimState st;
    st.step = p_->n;
    st.time = p_->t();
    for (int k = 0; k < kNumNodes; ++k) {
        const double q = p_->robot->q(p_->node_joint[k]);
        st.node[k] = {p_->sea[k].link_counts(q), p_->sea[k].motor_counts()};
    }
    return st;
}

const std::vector<std::string>& stick_point_names() {
    static const std::vector<std::string> names = {
        "r_sole", "r_ankle", "r_knee", "r_hip", "r_shoulder", "r_elbow", "r_wrist",
        "l_sole", "l_ankle", "l_knee", "l_hip", "l_shoulder", "l_elbow", "l_wrist",
        "waist", "torso"};
    return names;
}

RobotTruth Simulator::truth() const {
    const Impl& s = *p_;
    RobotTruth r;
    r.time = s.t();
    r.step = s.n;
    r.imu = s.imu();
    r.pelvis = s.robot->link_pose(s.waist);
    r.trunk = s.robot->link_pose(s.torso);
    r.pelvis_pitch = body_pitch(r.pelvis.linear());
    r.pelvis_roll = body_roll(r.pelvis.linear());
    r.torso_pitch = body_pitch(r.trunk.linear());
    r.torso_roll = body_roll(r.trunk.linear());
    r.com = s.robot->com();
    r.com_velocity = s.robot->com_velocity();
    const int nj = s.robot->num_joints();
    r.q.resize(nj);
    r.qd.resize(nj);
    r.tau.resize(nj);
    r.effort.resize(nj);
    for (int j = 0; j < nj; ++j) {
        r.q[j] = s.robot->q(j);
        r.qd[j] = s.robot->qd(j);
        r.tau[j] = s.robot->drive_torque(j);
        const double e = s.model.joints()[j].effort;
        r.effort[j] = s.robot->rigid(j) || !(e > 0) ? 0.0 : e;
    }
    for (int k = 0; k < kNumNodes; ++k) {
        const int j = s.node_joint[k];
        r.tau[j] = s.sea[k].spring_torque(r.q[j], r.qd[j]);
        r.effort[j] = 0;  // a spring: its drive's limits are the motor's (drive_saturation)
        r.motor_angle[k] = s.sea[k].theta();
        r.motor_velocity[k] = s.sea[k].omega();
        r.motor_command[k] = s.sea[k].commanded();
        r.motor_torque[k] = s.sea[k].realized();
        r.drive_speed[k] = s.sea[k].drive_speed();
        r.drive_saturation[k] = s.sea[k].saturation();
        r.board_state[k] = s.board_state[k];
    }
    for (int i = 0; i < 2; ++i) r.hand[i] = s.robot->point(s.wrist[i].body, s.wrist[i].pose.translation());
    r.contacts = s.forces;
    r.fall = s.fall.status();
    r.points.reserve(s.stick.size());
    for (const Frame& f : s.stick) r.points.push_back(s.robot->point(f.body, f.pose.translation()));
    return r;
}

double Simulator::time() const { return p_->t(); }
uint64_t Simulator::bound_redos() const { return p_->bound_redos; }
uint64_t Simulator::lcp_solves() const { return p_->lcp_solves; }
uint64_t Simulator::steps() const { return p_->n; }
const ScenarioConfig& Simulator::config() const { return p_->cfg; }
const std::vector<std::string>& Simulator::joint_names() const { return p_->names; }
const std::vector<PushEvent>& Simulator::push_events() const { return p_->events; }
const FallStatus& Simulator::fall() const { return p_->fall.status(); }

void Simulator::block_node(int node) {
    if (node < 1 || node > kNumNodes) throw std::out_of_range("node id");
    p_->robot->block(p_->node_joint[node - 1]);
}

Eigen::Vector3d Simulator::shoulder_axis_point() const { return p_->shoulder0; }
const ContactModel& Simulator::contacts() const { return *p_->contacts; }

}  // namespace wb::sim
