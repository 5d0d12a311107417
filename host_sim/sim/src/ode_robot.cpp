// ode_robot.cpp - build, pose and read the ODE articulated body.
#include "wb/sim/ode_robot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "wb/sim/implicit_drive.hpp"

namespace wb::sim {

namespace {

// Pose of an ODE body frame (origin at the body's COM).
void set_pose(dBodyID b, const Eigen::Isometry3d& body) {
    const Eigen::Vector3d p = body.translation();
    dBodySetPosition(b, p.x(), p.y(), p.z());
    const Eigen::Matrix3d& r = body.linear();
    dMatrix3 m = {r(0, 0), r(0, 1), r(0, 2), 0, r(1, 0), r(1, 1), r(1, 2), 0,
                  r(2, 0), r(2, 1), r(2, 2), 0};
    dBodySetRotation(b, m);
}

double wrap_pi(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

OdeRobot::OdeRobot(dWorldID world, const RobotModel& model, const std::vector<double>& q0,
                   const Eigen::Isometry3d& root, const ServoConfig& servo, double step,
                   const std::vector<bool>& rigid_in)
    : model_(model), fixed_group_(dJointGroupCreate(0)) {
    const auto& bs = model.bodies();
    const auto& js = model.joints();
    if (q0.size() != js.size()) throw std::runtime_error("q0 size mismatch");
    std::vector<bool> rigid = rigid_in;
    if (rigid.empty()) rigid.assign(js.size(), false);
    if (rigid.size() != js.size()) throw std::runtime_error("rigid size mismatch");

    // 1. Build configuration: every live joint at 0 (so each hinge's zero reference is the
    // URDF zero), every rigid joint at its q0 (the angle it is merged at).
    std::vector<double> qb(js.size(), 0.0);
    for (size_t j = 0; j < js.size(); ++j)
        if (rigid[j]) qb[j] = q0[j];
    const std::vector<Eigen::Isometry3d> t0 = model.forward_kinematics(qb, root);

    // 2. Rigid groups (bodies are ordered parents first): a body hung on a rigid joint joins
    // its parent's group.
    group_.assign(bs.size(), -1);
    std::vector<int> group_root;
    for (size_t i = 0; i < bs.size(); ++i) {
        if (!(bs[i].mass > 0)) throw std::runtime_error("massless body " + bs[i].name);
        const int pj = bs[i].parent_joint;
        if (pj >= 0 && rigid[pj]) {
            group_[i] = group_[js[pj].parent];
        } else {
            group_[i] = static_cast<int>(group_root.size());
            group_root.push_back(static_cast<int>(i));
        }
    }
    // 3. One ODE body per group: mass, COM and inertia composed in the world at t0; body axes =
    // the group root link's axes, origin at the group COM.
    link_in_body_.assign(bs.size(), Eigen::Isometry3d::Identity());
    for (size_t g = 0; g < group_root.size(); ++g) {
        const int r = group_root[g];
        std::vector<int> members;
        for (size_t i = 0; i < bs.size(); ++i)
            if (group_[i] == static_cast<int>(g)) members.push_back(static_cast<int>(i));
        double mass = 0;
        Eigen::Matrix3d inertia;
        Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
        if (members.size() == 1) {
            // Exactly the URDF numbers for an unmerged body.
            mass = bs[r].mass;
            inertia = bs[r].inertia;
            body = t0[r] * Eigen::Translation3d(bs[r].com);
        } else {
            Eigen::Vector3d c = Eigen::Vector3d::Zero();
            for (int i : members) {
                mass += bs[i].mass;
                c += bs[i].mass * (t0[i] * bs[i].com);
            }
            c /= mass;
            Eigen::Matrix3d iw = Eigen::Matrix3d::Zero();
            for (int i : members) {
                const Eigen::Matrix3d& ri = t0[i].linear();
                const Eigen::Vector3d d = t0[i] * bs[i].com - c;
                iw += ri * bs[i].inertia * ri.transpose() +
                      bs[i].mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
            }
            body.linear() = t0[r].linear();
            body.translation() = c;
            inertia = body.linear().transpose() * iw * body.linear();
        }
        if (members.size() == 1)
            link_in_body_[r] = Eigen::Isometry3d(Eigen::Translation3d(-bs[r].com));
        else
            for (int i : members) link_in_body_[i] = body.inverse() * t0[i];
        dBodyID b = dBodyCreate(world);
        dMass m;
        const Eigen::Matrix3d& I = inertia;
        dMassSetParameters(&m, mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2),
                           I(1, 2));
        dBodySetMass(b, &m);
        set_pose(b, body);
        bodies_.push_back(b);
        body_mass_.push_back(mass);
    }
    // 4. Hinges (limits as soft stops) and drive AMotors, for the live joints.
    drive_feedback_.resize(js.size());
    frames_.resize(js.size());
    const ErpCfm stop = erp_cfm(servo.stop_stiffness, servo.stop_damping, step);
    for (size_t k = 0; k < js.size(); ++k) {
        const Joint& j = js[k];
        if (rigid[k]) {
            hinges_.push_back(nullptr);
            drives_.push_back(nullptr);
            continue;
        }
        const Eigen::Isometry3d tj = t0[j.parent] * j.origin;
        const Eigen::Vector3d a = tj.linear() * j.axis, p = tj.translation();
        dJointID h = dJointCreateHinge(world, 0);
        dJointAttach(h, body(j.child), body(j.parent));
        dJointSetHingeAnchor(h, p.x(), p.y(), p.z());
        dJointSetHingeAxis(h, a.x(), a.y(), a.z());
        {
            // As ODE stores them: anchor_i = R_i^T (p - x_i), axis_i = R_i^T a/|a| (setAxes
            // normalises first), the user AMotor's axis normalize(R_1^T a) (setAxisValue).
            JointFrames& f = frames_[k];
            f.child = group_[j.child];
            f.parent = group_[j.parent];
            auto rot = [](dBodyID b) {
                const dReal* r = dBodyGetRotation(b);
                Eigen::Matrix3d m;
                m << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
                return m;
            };
            auto pos = [](dBodyID b) {
                const dReal* x = dBodyGetPosition(b);
                return Eigen::Vector3d(x[0], x[1], x[2]);
            };
            const dBodyID b1 = bodies_[f.child], b2 = bodies_[f.parent];
            const Eigen::Matrix3d r1 = rot(b1), r2 = rot(b2);
            const Eigen::Vector3d an = a.normalized();
            f.anchor1 = r1.transpose() * (p - pos(b1));
            f.anchor2 = r2.transpose() * (p - pos(b2));
            f.axis1 = r1.transpose() * an;
            f.axis2 = r2.transpose() * an;
            f.drive_axis1 = (r1.transpose() * a).normalized();
        }
        // ODE requires stops within [-pi, pi]; the shoulder pitch's -3.40 is cut to -pi.
        if (j.upper > j.lower) {
            dJointSetHingeParam(h, dParamLoStop, std::max(j.lower, -M_PI));
            dJointSetHingeParam(h, dParamHiStop, std::min(j.upper, M_PI));
            dJointSetHingeParam(h, dParamStopERP, stop.erp);
            dJointSetHingeParam(h, dParamStopCFM, stop.cfm);
            dJointSetHingeParam(h, dParamBounce, 0);
        }
        hinges_.push_back(h);

        dJointID d = dJointCreateAMotor(world, 0);
        dJointAttach(d, body(j.child), body(j.parent));
        dJointSetAMotorMode(d, dAMotorUser);
        dJointSetAMotorNumAxes(d, 1);
        dJointSetAMotorAxis(d, 0, 1, a.x(), a.y(), a.z());
        dJointSetAMotorParam(d, dParamFMax, 0);
        dJointSetFeedback(d, &drive_feedback_[k]);
        drives_.push_back(d);
    }

    // 5. Pose at q0: each group body from its root link.
    const std::vector<Eigen::Isometry3d> t = model.forward_kinematics(q0, root);
    for (size_t g = 0; g < group_root.size(); ++g) {
        const int r = group_root[g];
        set_pose(bodies_[g], t[r] * link_in_body_[r].inverse());
    }
    q_ = q0;
    qd_.assign(q0.size(), 0.0);
}

OdeRobot::~OdeRobot() {
    for (dJointID j : hinges_)
        if (j) dJointDestroy(j);
    for (dJointID j : drives_)
        if (j) dJointDestroy(j);
    dJointGroupDestroy(fixed_group_);
    for (dBodyID b : bodies_) dBodyDestroy(b);
}

void OdeRobot::sync() {
    for (size_t k = 0; k < hinges_.size(); ++k) {
        if (!hinges_[k]) continue;  // rigid: q0, 0
        // ODE's angle is in (-pi, pi]; keep the continuous one nearest the previous value.
        const double a = dJointGetHingeAngle(hinges_[k]);
        q_[k] += wrap_pi(a - q_[k]);
        qd_[k] = dJointGetHingeAngleRate(hinges_[k]);
    }
}

void OdeRobot::set_drive(int j, double vel, double cfm, double fmax) {
    if (!drives_[j]) return;  // rigid joint: nothing to drive
    dJointSetAMotorParam(drives_[j], dParamVel, vel);
    dJointSetAMotorParam(drives_[j], dParamCFM, cfm);
    dJointSetAMotorParam(drives_[j], dParamFMax, fmax);
}

void OdeRobot::set_drive_bound(int j, double fmax) {
    if (drives_[j]) dJointSetAMotorParam(drives_[j], dParamFMax, fmax);
}

void OdeRobot::release_drive(int j) {
    if (drives_[j]) dJointSetAMotorParam(drives_[j], dParamFMax, 0);
}

double OdeRobot::drive_torque(int j) const {
    if (!drives_[j]) return 0.0;  // rigid: no drive (the constraint torque is not read)
    // t1 is the torque on body 1, the child: +axis is the URDF-positive joint torque.
    const dJointFeedback& f = drive_feedback_[j];
    return joint_axis(j).dot(Eigen::Vector3d(f.t1[0], f.t1[1], f.t1[2]));
}

void OdeRobot::save_state() {
    saved_.resize(bodies_.size());
    for (size_t i = 0; i < bodies_.size(); ++i) {
        BodyState& b = saved_[i];
        dBodyID id = bodies_[i];
        std::copy_n(dBodyGetPosition(id), 3, b.pos);
        std::copy_n(dBodyGetQuaternion(id), 4, b.quat);
        std::copy_n(dBodyGetLinearVel(id), 3, b.vel);
        std::copy_n(dBodyGetAngularVel(id), 3, b.avel);
        std::copy_n(dBodyGetForce(id), 3, b.force);
        std::copy_n(dBodyGetTorque(id), 3, b.torque);
    }
}

void OdeRobot::restore_state() {
    for (size_t i = 0; i < bodies_.size(); ++i) {
        const BodyState& b = saved_[i];
        dBodyID id = bodies_[i];
        dBodySetPosition(id, b.pos[0], b.pos[1], b.pos[2]);
        // ODE derives the rotation matrix from the unit quaternion after every step, as this
        // call does (after renormalising it: a round-off change at most).
        dBodySetQuaternion(id, b.quat);
        dBodySetLinearVel(id, b.vel[0], b.vel[1], b.vel[2]);
        dBodySetAngularVel(id, b.avel[0], b.avel[1], b.avel[2]);
        dBodySetForce(id, b.force[0], b.force[1], b.force[2]);
        dBodySetTorque(id, b.torque[0], b.torque[1], b.torque[2]);
    }
}

void OdeRobot::block(int j) {
    const Joint& jt = model_.joints()[j];
    dJointID f = dJointCreateFixed(dBodyGetWorld(body(jt.child)), fixed_group_);
    if (group_[jt.child] == group_[jt.parent]) return;  // already rigid
    dJointAttach(f, body(jt.child), body(jt.parent));
    dJointSetFixed(f);
    blocks_.push_back(f);
}

Eigen::Isometry3d OdeRobot::link_pose(int i) const {
    const dReal* p = dBodyGetPosition(body(i));
    const dReal* r = dBodyGetRotation(body(i));
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
    t.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    return t * link_in_body_[i];
}

Eigen::Vector3d OdeRobot::point(int body, const Eigen::Vector3d& in_link) const {
    return link_pose(body) * in_link;
}

Eigen::Vector3d OdeRobot::com() const {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    double m = 0;
    for (size_t i = 0; i < bodies_.size(); ++i) {
        const dReal* p = dBodyGetPosition(bodies_[i]);
        const double mi = body_mass_[i];
        s += mi * Eigen::Vector3d(p[0], p[1], p[2]);
        m += mi;
    }
    return s / m;
}

Eigen::Vector3d OdeRobot::com_velocity() const {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    double m = 0;
    for (size_t i = 0; i < bodies_.size(); ++i) {
        const dReal* v = dBodyGetLinearVel(bodies_[i]);
        const double mi = body_mass_[i];
        s += mi * Eigen::Vector3d(v[0], v[1], v[2]);
        m += mi;
    }
    return s / m;
}

Eigen::Vector3d OdeRobot::joint_axis(int j) const {
    if (!hinges_[j]) {
        const Joint& jt = model_.joints()[j];
        return (link_pose(jt.parent) * jt.origin).linear() * jt.axis;
    }
    dVector3 a;
    dJointGetHingeAxis(hinges_[j], a);
    return {a[0], a[1], a[2]};
}

Eigen::Vector3d OdeRobot::joint_anchor(int j) const {
    if (!hinges_[j]) {
        const Joint& jt = model_.joints()[j];
        return (link_pose(jt.parent) * jt.origin).translation();
    }
    dVector3 a;
    dJointGetHingeAnchor(hinges_[j], a);
    return {a[0], a[1], a[2]};
}

}  // namespace wb::sim
