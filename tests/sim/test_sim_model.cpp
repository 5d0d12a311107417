// test_sim_model.cpp - URDF parsing, inertia rotation, ODE construction and joint sign
// conventions of wb_sim.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <ode/ode.h>

#include "check.hpp"
#include "wb/sim/ode_robot.hpp"
#include "wb/sim/simulator.hpp"
#include "wb/sim/urdf_model.hpp"

using namespace wb::sim;

namespace {

const char* kModel = WB_SIM_TEST_MODEL;

void model_counts() {
    const RobotModel m = RobotModel::load(kModel);
    CHECK(m.joints().size() == 23);
    CHECK(m.bodies().size() == 24);  // 23 joints + the Waist root
    // models/coman/README.md: 28.36 kg.
    CHECK_NEAR(m.total_mass(), 28.36, 0.005);
    // The wrist frame is 0.22 m below the elbow (plus 0.015 back): README 0.2205 m.
    CHECK_NEAR(m.frame("r_wrist").pose.translation().norm(), 0.2205, 0.0005);
    CHECK(m.bodies()[m.frame("r_wrist").body].name == "RElb");
    CHECK_NEAR(m.frame("l_sole").pose.translation().z(), -0.09, 1e-12);
}

// An inertial frame rotated 90 deg about z must swap ixx and iyy in link axes; the COM offset
// must be kept.
void inertia_rotation() {
    const char* path = "/tmp/wb_sim_test_rot.urdf";
    {
        std::ofstream f(path);
        f << R"(<robot name="r"><link name="a"><inertial><origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
<mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
<link name="b"><inertial><origin xyz="0 0 0" rpy="0.3 0 0"/><mass value="1"/>
<inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 1"/>
<axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>)";
    }
    const RobotModel m = RobotModel::load(path);
    std::remove(path);
    const Body& a = m.bodies()[0];
    CHECK_NEAR(a.inertia(0, 0), 2, 1e-12);
    CHECK_NEAR(a.inertia(1, 1), 1, 1e-12);
    CHECK_NEAR(a.inertia(2, 2), 3, 1e-12);
    CHECK_NEAR(a.com.z(), 0.3, 1e-15);
    // Rotation about x by 0.3: Iyy' = 2 c^2 + 3 s^2, Iyz' = (2 - 3)... = -(3-2) c s sign per R I R^T.
    const Body& b = m.bodies()[1];
    const double c = std::cos(0.3), s = std::sin(0.3);
    CHECK_NEAR(b.inertia(1, 1), 2 * c * c + 3 * s * s, 1e-12);
    CHECK_NEAR(b.inertia(2, 2), 2 * s * s + 3 * c * c, 1e-12);
    CHECK_NEAR(b.inertia(1, 2), (2 - 3) * c * s, 1e-12);
    CHECK_NEAR(b.inertia(1, 2), b.inertia(2, 1), 0);
}

// Largest difference between the ODE link poses and the model's forward kinematics
// (translation in m, rotation matrix entries), over every link.
double worst_pose_error(const OdeRobot& r, const std::vector<Eigen::Isometry3d>& fk) {
    double worst = 0;
    for (size_t i = 0; i < fk.size(); ++i) {
        const Eigen::Isometry3d t = r.link_pose(static_cast<int>(i));
        worst = std::max(worst, (t.translation() - fk[i].translation()).norm());
        worst = std::max(worst, (t.linear() - fk[i].linear()).norm());
    }
    return worst;
}

// ODE bodies: mass and inertia as in the model; hinge angles read the posture back with the URDF
// sign; link poses agree with the model's forward kinematics.
void ode_build() {
    dInitODE2(0);
    const RobotModel m = RobotModel::load(kModel);
    std::vector<double> q(m.joints().size(), 0.0);
    for (size_t j = 0; j < q.size(); ++j) q[j] = 0.05 * static_cast<double>(j % 7) - 0.1;
    Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
    root.translation() = Eigen::Vector3d(0.1, -0.2, 1.0);
    dWorldID w = dWorldCreate();
    {
        ServoConfig sc;
        OdeRobot r(w, m, q, root, sc, 0.001);
        for (size_t j = 0; j < q.size(); ++j)
            CHECK_NEAR(dJointGetHingeAngle(r.hinge(static_cast<int>(j))), q[j], 1e-9);
        const std::vector<Eigen::Isometry3d> fk = m.forward_kinematics(q, root);
        CHECK_LE(worst_pose_error(r, fk), 1e-9);
        for (size_t i = 0; i < fk.size(); ++i) {
            dMass dm;
            dBodyGetMass(r.body(static_cast<int>(i)), &dm);
            CHECK_NEAR(dm.mass, m.bodies()[i].mass, 1e-12);
            CHECK_NEAR(dm.I[1], m.bodies()[i].inertia(0, 1), 1e-15);
            CHECK_NEAR(dm.c[0], 0, 0);  // body origin at the COM
        }
        // Hinge axes in the world are the URDF axes carried by the parent's pose.
        for (size_t j = 0; j < q.size(); ++j) {
            const Joint& jt = m.joints()[j];
            const Eigen::Vector3d a = (fk[jt.parent] * jt.origin).linear() * jt.axis;
            CHECK_LE((r.joint_axis(static_cast<int>(j)) - a).norm(), 1e-9);
        }
    }
    dWorldDestroy(w);
}

// Whole-body inertia about the whole-body COM, world axes, from (mass, COM, inertia, pose) terms.
struct Lump {
    double m;
    Eigen::Vector3d c;   // world COM
    Eigen::Matrix3d I;   // about c, world axes
};
Eigen::Matrix3d total_inertia(const std::vector<Lump>& ls, Eigen::Vector3d* com) {
    double m = 0;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const Lump& l : ls) m += l.m, c += l.m * l.c;
    c /= m;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (const Lump& l : ls) {
        const Eigen::Vector3d d = l.c - c;
        I += l.I + l.m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    *com = c;
    return I;
}

// Rigid held joints (merged bodies), at a posture with every joint off zero (the rigid ones
// too): every link pose is still the forward kinematics, live hinges read their angles, the
// merged bodies carry the whole mass, and the whole-body COM and inertia are the 24-body ones.
void ode_build_rigid() {
    dInitODE2(0);
    const RobotModel m = RobotModel::load(kModel);
    std::vector<double> q(m.joints().size(), 0.0);
    for (size_t j = 0; j < q.size(); ++j) q[j] = 0.05 * static_cast<double>(j % 7) - 0.1;
    std::vector<bool> rigid(q.size(), false);
    for (const std::string& n : ScenarioConfig{}.solver.rigid_joints) rigid[m.joint_index(n)] = true;
    Eigen::Isometry3d root = Eigen::Isometry3d::Identity();
    root.translation() = Eigen::Vector3d(0.1, -0.2, 1.0);
    dWorldID w = dWorldCreate();
    {
        ServoConfig sc;
        OdeRobot r(w, m, q, root, sc, 0.001, rigid);
        // Each rigid joint merges its child body into its parent's (7 by default: WaistSag is
        // live since the waist roll loop).
        const int n_rigid = static_cast<int>(ScenarioConfig{}.solver.rigid_joints.size());
        CHECK(n_rigid == 7);
        CHECK(r.num_ode_bodies() == static_cast<int>(m.bodies().size()) - n_rigid);
        const std::vector<Eigen::Isometry3d> fk = m.forward_kinematics(q, root);
        CHECK_LE(worst_pose_error(r, fk), 1e-9);
        for (size_t j = 0; j < q.size(); ++j) {
            CHECK(r.rigid(static_cast<int>(j)) == rigid[j]);
            if (!rigid[j]) CHECK_NEAR(dJointGetHingeAngle(r.hinge(static_cast<int>(j))), q[j], 1e-9);
            CHECK_NEAR(r.q(static_cast<int>(j)), q[j], 0);
            const Joint& jt = m.joints()[j];
            const Eigen::Vector3d a = (fk[jt.parent] * jt.origin).linear() * jt.axis;
            CHECK_LE((r.joint_axis(static_cast<int>(j)) - a).norm(), 1e-9);
        }
        std::vector<Lump> model_lumps, ode_lumps;
        for (size_t i = 0; i < fk.size(); ++i) {
            const Body& b = m.bodies()[i];
            const Eigen::Matrix3d R = fk[i].linear();
            model_lumps.push_back({b.mass, fk[i] * b.com, R * b.inertia * R.transpose()});
        }
        std::vector<dBodyID> distinct;
        for (size_t k = 0; k < fk.size(); ++k) {
            dBodyID c = r.body(static_cast<int>(k));
            if (std::find(distinct.begin(), distinct.end(), c) == distinct.end())
                distinct.push_back(c);
        }
        CHECK(static_cast<int>(distinct.size()) == r.num_ode_bodies());
        for (dBodyID b : distinct) {
            dMass dm;
            dBodyGetMass(b, &dm);
            const dReal* p = dBodyGetPosition(b);
            const dReal* R = dBodyGetRotation(b);
            Eigen::Matrix3d Rm, Ib;
            Rm << R[0], R[1], R[2], R[4], R[5], R[6], R[8], R[9], R[10];
            for (int u = 0; u < 3; ++u)
                for (int v = 0; v < 3; ++v) Ib(u, v) = dm.I[4 * u + v];
            CHECK_NEAR(dm.c[0], 0, 0);
            ode_lumps.push_back({dm.mass, Eigen::Vector3d(p[0], p[1], p[2]), Rm * Ib * Rm.transpose()});
        }
        Eigen::Vector3d c_model, c_ode;
        const Eigen::Matrix3d I_model = total_inertia(model_lumps, &c_model);
        const Eigen::Matrix3d I_ode = total_inertia(ode_lumps, &c_ode);
        CHECK_LE((c_model - c_ode).norm(), 1e-12);
        CHECK_LE((r.com() - c_model).norm(), 1e-12);
        CHECK_LE((I_model - I_ode).norm(), 1e-12);
        double mass = 0;
        for (const Lump& l : ode_lumps) mass += l.m;
        CHECK_NEAR(mass, m.total_mass(), 1e-12);
    }
    dWorldDestroy(w);
}

// The standing robot: soles on the floor, CoM where the README's forward kinematics puts it.
void stance_geometry() {
    ScenarioConfig c;
    c.wall.enabled = false;
    Simulator sim(c);
    const RobotTruth t = sim.truth();
    // models/coman/README.md: CoM 0.51 m above the sole with knees bent (hip -0.45, knee 0.9,
    // ankle -0.45); our posture also bends the elbows by 0.1 rad.
    CHECK_NEAR(t.com.z(), 0.51, 0.01);
    CHECK_NEAR(t.pelvis_pitch, 0, 1e-12);
    // Shoulder pitch axis above the sole: README 0.80 m bent.
    CHECK_NEAR(sim.shoulder_axis_point().z(), 0.80, 0.01);
    // Hands hang ~0.18 + 0.22 below the shoulder.
    CHECK(t.hand[0].z() < sim.shoulder_axis_point().z() - 0.35);
    CHECK(t.hand[0].y() < 0 && t.hand[1].y() > 0);  // [0] right (-y), [1] left
}

}  // namespace

int main() {
    RUN(model_counts);
    RUN(inertia_rotation);
    RUN(ode_build);
    RUN(ode_build_rigid);
    RUN(stance_geometry);
    return check::summary("sim_model");
}
