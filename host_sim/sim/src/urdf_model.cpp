// urdf_model.cpp - urdfdom -> RobotModel.
#include "wb/sim/urdf_model.hpp"

#include <functional>
#include <stdexcept>
#include <urdf_parser/urdf_parser.h>

namespace wb::sim {

namespace {

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                     .normalized()
                     .toRotationMatrix();
    return t;
}

bool has_mass(const urdf::LinkConstSharedPtr& l) { return l->inertial && l->inertial->mass > 0; }

}  // namespace

RobotModel RobotModel::load(const std::string& urdf_path) {
    urdf::ModelInterfaceSharedPtr m = urdf::parseURDFFile(urdf_path);
    if (!m) throw std::runtime_error("cannot parse URDF " + urdf_path);
    RobotModel r;

    // Depth-first from the root: `owner` is the massive body a massless link is attached to,
    // `in_owner` its pose in that body's link frame.
    std::function<void(const urdf::LinkConstSharedPtr&, int, const Eigen::Isometry3d&)> visit =
        [&](const urdf::LinkConstSharedPtr& link, int owner, const Eigen::Isometry3d& in_owner) {
            int self = owner;
            Eigen::Isometry3d self_pose = in_owner;
            const urdf::JointConstSharedPtr& pj = link->parent_joint;
            const bool revolute = pj && (pj->type == urdf::Joint::REVOLUTE);
            if (pj && !revolute && pj->type != urdf::Joint::FIXED)
                throw std::runtime_error("unsupported joint type at " + pj->name);
            if (has_mass(link) || revolute || owner < 0) {
                if (pj && !revolute && owner >= 0)
                    throw std::runtime_error("massive link on a fixed joint (not merged): " +
                                             link->name);
                Body b;
                b.name = link->name;
                if (has_mass(link)) {
                    const urdf::Inertial& in = *link->inertial;
                    const Eigen::Isometry3d ti = to_iso(in.origin);
                    Eigen::Matrix3d ic;
                    ic << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
                    b.mass = in.mass;
                    b.com = ti.translation();
                    // URDF gives the tensor in the inertial frame; rotate it to link axes.
                    b.inertia = ti.linear() * ic * ti.linear().transpose();
                }
                self = static_cast<int>(r.bodies_.size());
                if (revolute) {
                    if (owner < 0) throw std::runtime_error("revolute joint above the root");
                    Joint j;
                    j.name = pj->name;
                    j.parent = owner;
                    j.child = self;
                    j.origin = in_owner * to_iso(pj->parent_to_joint_origin_transform);
                    j.axis = Eigen::Vector3d(pj->axis.x, pj->axis.y, pj->axis.z).normalized();
                    if (pj->limits) {
                        j.lower = pj->limits->lower;
                        j.upper = pj->limits->upper;
                        j.effort = pj->limits->effort;
                        j.velocity = pj->limits->velocity;
                    }
                    if (pj->dynamics) j.damping = pj->dynamics->damping;
                    b.parent_joint = static_cast<int>(r.joints_.size());
                    r.joints_.push_back(j);
                }
                r.bodies_.push_back(b);
                self_pose = Eigen::Isometry3d::Identity();
            } else {
                r.frames_.push_back({link->name, owner, in_owner});
            }
            for (const urdf::LinkSharedPtr& c : link->child_links) {
                Eigen::Isometry3d next = self_pose;
                if (c->parent_joint && c->parent_joint->type == urdf::Joint::FIXED)
                    next = self_pose * to_iso(c->parent_joint->parent_to_joint_origin_transform);
                visit(c, self, next);
            }
        };

    // The URDF root (base_link) is massless with the Waist on a fixed joint: start at the first
    // massive link down that chain so the pelvis is the root body.
    urdf::LinkConstSharedPtr root = m->getRoot();
    Eigen::Isometry3d root_offset = Eigen::Isometry3d::Identity();
    while (!has_mass(root) && root->child_links.size() == 1 &&
           root->child_links[0]->parent_joint->type == urdf::Joint::FIXED) {
        root_offset = root_offset * to_iso(root->child_links[0]->parent_joint
                                               ->parent_to_joint_origin_transform);
        root = root->child_links[0];
    }
    if (!root_offset.isApprox(Eigen::Isometry3d::Identity()))
        throw std::runtime_error("root offset not supported");
    visit(root, -1, Eigen::Isometry3d::Identity());
    return r;
}

int RobotModel::body_index(const std::string& name) const {
    for (size_t i = 0; i < bodies_.size(); ++i)
        if (bodies_[i].name == name) return static_cast<int>(i);
    return -1;
}

int RobotModel::joint_index(const std::string& name) const {
    for (size_t i = 0; i < joints_.size(); ++i)
        if (joints_[i].name == name) return static_cast<int>(i);
    return -1;
}

const Frame& RobotModel::frame(const std::string& name) const {
    for (const Frame& f : frames_)
        if (f.name == name) return f;
    throw std::runtime_error("no frame " + name);
}

double RobotModel::total_mass() const {
    double m = 0;
    for (const Body& b : bodies_) m += b.mass;
    return m;
}

std::vector<Eigen::Isometry3d> RobotModel::forward_kinematics(
    const std::vector<double>& q, const Eigen::Isometry3d& root) const {
    std::vector<Eigen::Isometry3d> t(bodies_.size(), root);
    for (size_t i = 0; i < bodies_.size(); ++i) {
        const int ji = bodies_[i].parent_joint;
        if (ji < 0) continue;
        const Joint& j = joints_[ji];
        t[i] = t[j.parent] * j.origin * Eigen::AngleAxisd(q.at(ji), j.axis);
    }
    return t;
}

}  // namespace wb::sim
