// ode_robot.cpp - build, pose and read the ODE articulated body.
#include "wb/sim/ode_robot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "wb/sim/implicit_drive.hpp"

namespace wb::sim {

namespace {

void set_pose(dBodyID b, const Eigen::Isometry3d& link, const Eigen::Vector3d& com) {
    const Eigen::Vector3d p = link * com;
    dBodySetPosition(b, p.x(), p.y(), p.z());
    const Eigen::Matrix3d& r = link.linear();
    dMatrix3 m = {r(0, 0), r(0, 1), r(0, 2), 0, r(1, 0), r(1, 1), r(1, 2), 0,
                  r(2, 0), r(2, 1), r(2, 2), 0};
    dBodySetRotation(b, m);
}

double wrap_pi(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

OdeRobot::OdeRobot(dWorldID world, const RobotModel& model, const std::vector<double>& q0,
                   const Eigen::Isometry3d& root, const ServoConfig& servo, double step)
    : model_(model), fixed_group_(dJointGroupCreate(0)) {
    const auto& bs = model.bodies();
    const auto& js = model.joints();
    if (q0.size() != js.size()) throw std::runtime_error("q0 size mismatch");

    // 1. Bodies at q = 0 so that every hinge's zero reference is the URDF zero.
    const std::vector<double> zero(js.size(), 0.0);
    const std::vector<Eigen::Isometry3d> t0 = model.forward_kinematics(zero, root);
    for (size_t i = 0; i < bs.size(); ++i) {
        if (!(bs[i].mass > 0)) throw std::runtime_error("massless body " + bs[i].name);
        dBodyID b = dBodyCreate(world);
        dMass m;
        const Eigen::Matrix3d& I = bs[i].inertia;
        dMassSetParameters(&m, bs[i].mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1),
                           I(0, 2), I(1, 2));
        dBodySetMass(b, &m);
        set_pose(b, t0[i], bs[i].com);
        bodies_.push_back(b);
    }

    // 2. Hinges (limits as soft stops) and drive AMotors.
    drive_feedback_.resize(js.size());
    const ErpCfm stop = erp_cfm(servo.stop_stiffness, servo.stop_damping, step);
    for (size_t k = 0; k < js.size(); ++k) {
        const Joint& j = js[k];
        const Eigen::Isometry3d tj = t0[j.parent] * j.origin;
        const Eigen::Vector3d a = tj.linear() * j.axis, p = tj.translation();
        dJointID h = dJointCreateHinge(world, 0);
        dJointAttach(h, bodies_[j.child], bodies_[j.parent]);
        dJointSetHingeAnchor(h, p.x(), p.y(), p.z());
        dJointSetHingeAxis(h, a.x(), a.y(), a.z());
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
        dJointAttach(d, bodies_[j.child], bodies_[j.parent]);
        dJointSetAMotorMode(d, dAMotorUser);
        dJointSetAMotorNumAxes(d, 1);
        dJointSetAMotorAxis(d, 0, 1, a.x(), a.y(), a.z());
        dJointSetAMotorParam(d, dParamFMax, 0);
        dJointSetFeedback(d, &drive_feedback_[k]);
        drives_.push_back(d);
    }

    // 3. Pose at q0.
    const std::vector<Eigen::Isometry3d> t = model.forward_kinematics(q0, root);
    for (size_t i = 0; i < bs.size(); ++i) set_pose(bodies_[i], t[i], bs[i].com);
    q_ = q0;
    qd_.assign(q0.size(), 0.0);
}

OdeRobot::~OdeRobot() {
    for (dJointID j : hinges_) dJointDestroy(j);
    for (dJointID j : drives_) dJointDestroy(j);
    dJointGroupDestroy(fixed_group_);
    for (dBodyID b : bodies_) dBodyDestroy(b);
}

void OdeRobot::sync() {
    for (size_t k = 0; k < hinges_.size(); ++k) {
        // ODE's angle is in (-pi, pi]; keep the continuous one nearest the previous value.
        const double a = dJointGetHingeAngle(hinges_[k]);
        q_[k] += wrap_pi(a - q_[k]);
        qd_[k] = dJointGetHingeAngleRate(hinges_[k]);
    }
}

void OdeRobot::set_drive(int j, double vel, double cfm, double fmax) {
    dJointSetAMotorParam(drives_[j], dParamVel, vel);
    dJointSetAMotorParam(drives_[j], dParamCFM, cfm);
    dJointSetAMotorParam(drives_[j], dParamFMax, fmax);
}

void OdeRobot::release_drive(int j) { dJointSetAMotorParam(drives_[j], dParamFMax, 0); }

double OdeRobot::drive_torque(int j) const {
    // t1 is the torque on body 1, the child: +axis is the URDF-positive joint torque.
    const dJointFeedback& f = drive_feedback_[j];
    return joint_axis(j).dot(Eigen::Vector3d(f.t1[0], f.t1[1], f.t1[2]));
}

void OdeRobot::block(int j) {
    const Joint& jt = model_.joints()[j];
    dJointID f = dJointCreateFixed(dBodyGetWorld(bodies_[jt.child]), fixed_group_);
    dJointAttach(f, bodies_[jt.child], bodies_[jt.parent]);
    dJointSetFixed(f);
    blocks_.push_back(f);
}

Eigen::Isometry3d OdeRobot::link_pose(int i) const {
    const dReal* p = dBodyGetPosition(bodies_[i]);
    const dReal* r = dBodyGetRotation(bodies_[i]);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
    t.translation() = Eigen::Vector3d(p[0], p[1], p[2]) - t.linear() * model_.bodies()[i].com;
    return t;
}

Eigen::Vector3d OdeRobot::point(int body, const Eigen::Vector3d& in_link) const {
    return link_pose(body) * in_link;
}

Eigen::Vector3d OdeRobot::com() const {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    double m = 0;
    for (size_t i = 0; i < bodies_.size(); ++i) {
        const dReal* p = dBodyGetPosition(bodies_[i]);
        const double mi = model_.bodies()[i].mass;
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
        const double mi = model_.bodies()[i].mass;
        s += mi * Eigen::Vector3d(v[0], v[1], v[2]);
        m += mi;
    }
    return s / m;
}

Eigen::Vector3d OdeRobot::joint_axis(int j) const {
    dVector3 a;
    dJointGetHingeAxis(hinges_[j], a);
    return {a[0], a[1], a[2]};
}

Eigen::Vector3d OdeRobot::joint_anchor(int j) const {
    dVector3 a;
    dJointGetHingeAnchor(hinges_[j], a);
    return {a[0], a[1], a[2]};
}

}  // namespace wb::sim
