// ode_robot.hpp - a RobotModel as ODE bodies and joints.
//
// Bodies: ODE puts a body's origin at its centre of mass, so each ODE body frame is the URDF
// link frame translated to the COM (axes = link axes); the inertia tensor is the URDF one
// rotated into link axes (RobotModel does that) and set with c = 0. Link poses are recovered as
// T_link = T_body * translate(-com).
//
// Joints: per revolute joint one hinge (kinematics + end stops as soft ERP/CFM rows) and one
// one-axis user AMotor (the drive: implicit PD, or the SEA spring). The hinge is attached as
// (child, parent): ODE measures the hinge angle and applies positive motor force to body 1, so
// this order makes the ODE angle, rate and torque the URDF's (child about +axis w.r.t. parent).
// The drive is a separate joint because ODE merges a hinge's own motor with its limit row at a
// stop ("fudge factor"), and the elbow rests near its 0-rad stop.
//
// Rigid joints (optional, SolverConfig::rigid_joints): a joint marked rigid has no ODE joint;
// its child body is merged into its parent's ODE body at the joint's initial angle (mass,
// COM and inertia composed; the ODE body's axes are the group root link's, origin at the group
// COM). q() stays the initial angle, qd() 0, drive_torque() 0; link poses of merged links are
// the group body's pose times a constant offset (link_in_body()).
#pragma once

#include <Eigen/Geometry>
#include <ode/ode.h>
#include <vector>

#include "wb/sim/config.hpp"
#include "wb/sim/urdf_model.hpp"

namespace wb::sim {

class OdeRobot {
public:
    // Builds the robot in `world` at joint angles q0 with the root (pelvis) link at `root`.
    // rigid: per model joint, true = merged rigidly at q0 (empty: none).
    OdeRobot(dWorldID world, const RobotModel& model, const std::vector<double>& q0,
             const Eigen::Isometry3d& root, const ServoConfig& servo, double step,
             const std::vector<bool>& rigid = {});
    ~OdeRobot();
    OdeRobot(const OdeRobot&) = delete;
    OdeRobot& operator=(const OdeRobot&) = delete;

    const RobotModel& model() const { return model_; }
    int num_joints() const { return static_cast<int>(hinges_.size()); }
    // The ODE body carrying model body i (shared by the links of one rigid group).
    dBodyID body(int i) const { return bodies_[group_[i]]; }
    // Model link i's frame in its ODE body's frame (translate(-com) for an unmerged body).
    const Eigen::Isometry3d& link_in_body(int i) const { return link_in_body_[i]; }
    int num_ode_bodies() const { return static_cast<int>(bodies_.size()); }
    dJointID hinge(int j) const { return hinges_[j]; }  // nullptr for a rigid joint
    bool rigid(int j) const { return hinges_[j] == nullptr; }

    // Joint angle, continuous (unwrapped across ODE's +-pi), and rate; updated by sync().
    double q(int j) const { return q_[j]; }
    double qd(int j) const { return qd_[j]; }
    void sync();  // call after every world step

    // Drive row of joint j: implicit spring-damper (implicit_drive.hpp), force bounded by fmax.
    void set_drive(int j, double vel, double cfm, double fmax);
    void release_drive(int j);  // no drive force
    void set_drive_bound(int j, double fmax);  // the force bound only
    double drive_torque(int j) const;  // torque the drive applied in the last step (URDF sign)
    // Locks joint j at its current angle with a fixed joint (tests: "link blocked").
    void block(int j);

    // Body poses, velocities and accumulated forces, to take a world step again (the contact
    // joints of the step stay as they are).
    void save_state();
    void restore_state();

    Eigen::Isometry3d link_pose(int body) const;
    Eigen::Vector3d point(int body, const Eigen::Vector3d& in_link) const;  // world
    Eigen::Vector3d com() const;  // whole-body centre of mass, world
    Eigen::Vector3d com_velocity() const;
    Eigen::Vector3d joint_axis(int j) const;  // world
    Eigen::Vector3d joint_anchor(int j) const;

    // What ODE keeps of a live joint in its bodies' frames, computed as ODE computes it when the
    // hinge and the drive are set up (joint.cpp setAnchors/setAxes, amotor.cpp setAxisValue), for
    // TreeStep, which forms the same rows (tree_step.hpp). Bodies are ODE body indices.
    struct JointFrames {
        int child = -1, parent = -1;       // ODE body 1 and body 2 of the hinge and the drive
        Eigen::Vector3d anchor1, anchor2;  // hinge anchor in body 1 / body 2 coordinates
        Eigen::Vector3d axis1, axis2;      // hinge axis in body 1 / body 2 coordinates
        Eigen::Vector3d drive_axis1;       // the AMotor's axis, body 1 relative (rel = 1)
    };
    const JointFrames& frames(int j) const { return frames_[j]; }
    dJointID drive(int j) const { return drives_[j]; }  // nullptr for a rigid joint
    dBodyID ode_body(int g) const { return bodies_[g]; }
    dJointFeedback& drive_feedback(int j) { return drive_feedback_[j]; }
    bool has_blocks() const { return !blocks_.empty(); }  // block() used: fixed joints

private:
    const RobotModel& model_;
    dJointGroupID fixed_group_;
    std::vector<dBodyID> bodies_;          // ODE bodies (one per rigid group)
    std::vector<double> body_mass_;        // per ODE body
    std::vector<int> group_;               // model body -> ODE body
    std::vector<Eigen::Isometry3d> link_in_body_;  // per model body
    std::vector<dJointID> hinges_, drives_;  // per model joint; nullptr when rigid
    std::vector<dJointFeedback> drive_feedback_;  // sized once: ODE keeps the pointers
    std::vector<double> q_, qd_;
    std::vector<dJointID> blocks_;
    std::vector<JointFrames> frames_;  // per model joint
    struct BodyState {
        dReal pos[3], quat[4], vel[3], avel[3], force[3], torque[3];
    };
    std::vector<BodyState> saved_;
};

}  // namespace wb::sim
