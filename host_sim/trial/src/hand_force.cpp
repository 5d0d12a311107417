// hand_force.cpp - see hand_force.hpp.
#include "wb/trial/hand_force.hpp"

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wb::trial {

namespace {

int need_joint(const sim::RobotModel& m, const char* name) {
    const int j = m.joint_index(name);
    if (j < 0) throw std::runtime_error(std::string("hand force: model has no joint ") + name);
    return j;
}

// True when joint j lies on the chain from body b to the root.
bool moves(const sim::RobotModel& m, int j, int b) {
    // bounded: each step goes to a parent, and the tree has bodies().size() levels at most
    for (size_t guard = 0; b >= 0 && guard <= m.bodies().size(); ++guard) {
        const int pj = m.bodies()[b].parent_joint;
        if (pj < 0) return false;
        if (pj == j) return true;
        b = m.joints()[pj].parent;
    }
    return false;
}

}  // namespace

HandForceEstimator::HandForceEstimator(const sim::RobotModel& model, double gravity)
    : model_(model), g_(gravity) {
    const char* names[2][3] = {{"RShSag", "RElbj", "r_wrist"}, {"LShSag", "LElbj", "l_wrist"}};
    for (int a = 0; a < 2; ++a) {
        Arm& arm = arms_[a];
        for (int k = 0; k < 2; ++k) {
            arm.joint[k] = need_joint(model, names[a][k]);
            for (size_t b = 0; b < model.bodies().size(); ++b)
                if (moves(model, arm.joint[k], static_cast<int>(b)))
                    arm.subtree[k].push_back(static_cast<int>(b));
        }
        const sim::Frame& w = model.frame(names[a][2]);
        arm.wrist_body = w.body;
        arm.wrist_in_body = w.pose.translation();
    }
}

std::array<HandForce, 2> HandForceEstimator::estimate(const std::vector<Eigen::Isometry3d>& link,
                                                      const Eigen::Matrix3d& torso,
                                                      const std::array<double, 4>& tau_s,
                                                      const std::array<double, 4>& qd,
                                                      const std::array<double, 4>& sample_t,
                                                      const Eigen::Vector3d& base_accel,
                                                      const std::array<Eigen::Vector2d, 2>& contact_offset) {
    for (int n = 0; n < 4; ++n) {
        if (sample_t[n] < 0 || sample_t[n] <= last_t_[n]) continue;  // nothing new
        if (last_t_[n] >= 0) {
            // The telemetry's rate has a resolution of 1/64 rad/s: over one 5 ms period that is
            // 3 rad/s^2, or 0.15 Nm at the shoulder, 1 N of wall force at a hand 0.16 m below
            // it. A first-order low-pass at kAccelHz (design) takes it down to a third.
            const double dt = sample_t[n] - last_t_[n];
            const double w = 2 * M_PI * kAccelHz * dt;
            qdd_[n] += w / (1 + w) * ((qd[n] - last_qd_[n]) / dt - qdd_[n]);
        }
        last_t_[n] = sample_t[n];
        last_qd_[n] = qd[n];
    }
    std::array<HandForce, 2> out;
    const Eigen::Vector3d gvec(0, 0, -g_);
    const Eigen::Vector3d geff = gvec - base_accel;  // d'Alembert: the base's acceleration
    const Eigen::Vector3d xs = torso.col(0), zs = torso.col(2);
    for (int a = 0; a < 2; ++a) {
        const Arm& arm = arms_[a];
        const Eigen::Vector3d hand = link[arm.wrist_body] * arm.wrist_in_body +
                                     contact_offset[a].x() * xs + contact_offset[a].y() * zs;
        Eigen::Matrix2d A;
        Eigen::Vector2d rhs;
        std::array<Eigen::Vector3d, 2> axis, o;
        for (int k = 0; k < 2; ++k) {
            const sim::Joint& j = model_.joints()[arm.joint[k]];
            axis[k] = link[j.child].linear() * j.axis;
            o[k] = link[j.child].translation();
        }
        // joint-space inertia of the two joints: the elbow's subtree is inside the shoulder's
        Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
        for (int k = 0; k < 2; ++k) {
            for (int b : arm.subtree[k]) {
                const sim::Body& body = model_.bodies()[b];
                const Eigen::Vector3d c = link[b] * body.com;
                const Eigen::Matrix3d Iw =
                    link[b].linear() * body.inertia * link[b].linear().transpose();
                for (int l = 0; l <= k; ++l) {  // b moves with joint l <= k too
                    const double mkl = body.mass * axis[k].cross(c - o[k]).dot(axis[l].cross(c - o[l])) +
                                       axis[k].dot(Iw * axis[l]);
                    M(k, l) += mkl;
                    if (l != k) M(l, k) += mkl;
                }
            }
        }
        const Eigen::Vector2d qdd(qdd_[2 * a], qdd_[2 * a + 1]);
        out[a].inertial_torque = M * qdd;
        for (int k = 0; k < 2; ++k) {
            const sim::Joint& j = model_.joints()[arm.joint[k]];
            double tau_g = 0, tau_w = 0;  // the weight alone, and with the base's acceleration
            for (int b : arm.subtree[k]) {
                const sim::Body& body = model_.bodies()[b];
                const Eigen::Vector3d r = link[b] * body.com - o[k];
                tau_g += axis[k].dot(r.cross(body.mass * gvec));
                tau_w += axis[k].dot(r.cross(body.mass * geff));
            }
            out[a].gravity_torque(k) = tau_g;
            const Eigen::Vector3d rh = hand - o[k];
            A(k, 0) = axis[k].dot(rh.cross(xs));
            A(k, 1) = axis[k].dot(rh.cross(zs));
            const int node = 2 * a + k;
            rhs(k) = out[a].inertial_torque(k) - tau_s[node] - tau_w + j.damping * qd[node];
        }
        const Eigen::JacobiSVD<Eigen::Matrix2d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Eigen::Vector2d sv = svd.singularValues();
        if (!(sv(0) > 0) || sv(1) < kMinConditionRatio * sv(0)) continue;  // not observable
        out[a].f = svd.solve(rhs);
        out[a].valid = out[a].f.allFinite();
    }
    return out;
}

}  // namespace wb::trial
