// tree_step.cpp - dWorldStep's rows for the robot tree, solved by block elimination and a small
// LCP (tree_step.hpp has the why). Row formulas: ODE 0.16 joints (hinge.cpp, amotor.cpp via
// joint.cpp addLimot, contact.cpp) and step.cpp; every number comes from the ODE objects.
#include "wb/sim/tree_step.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "wb/sim/contact.hpp"
#include "wb/sim/ode_robot.hpp"

namespace wb::sim {

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
// A node's block: 6 for a body, the joint's unbounded rows (5 or 6) for a joint.
using Mat6 = Eigen::Matrix<double, 6, 6>;

Mat3 rotation(dBodyID b) {
    const dReal* r = dBodyGetRotation(b);
    Mat3 m;
    m << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
    return m;
}

Vec3 v3(const dReal* p) { return {p[0], p[1], p[2]}; }

Mat3 cross_matrix(const Vec3& a) {  // [a]x: [a]x v = a x v
    Mat3 m;
    m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
    return m;
}

// The inverse of a symmetric definite 6 x 6 pivot (sign +1: positive, -1: negative definite),
// through the Cholesky factor L of sign * d: d^-1 = sign * L^-T L^-1. Written out because Eigen's
// LLT of a fixed 6 x 6 runs its generic blocked triangular solver: measured 22 % of a step
// (1900 instructions a pivot) against under 500 here; the arithmetic is the same.
Mat6 definite_inverse(const Mat6& d, double sign) {
    double l[6][6] = {};
    for (int j = 0; j < 6; ++j) {
        double s = sign * d(j, j);
        for (int k = 0; k < j; ++k) s -= l[j][k] * l[j][k];
        l[j][j] = std::sqrt(s);
        const double inv = 1 / l[j][j];
        for (int i = j + 1; i < 6; ++i) {
            double t = sign * d(i, j);
            for (int k = 0; k < j; ++k) t -= l[i][k] * l[j][k];
            l[i][j] = t * inv;
        }
    }
    double m[6][6] = {};  // M = L^-1, lower triangular
    for (int j = 0; j < 6; ++j) {
        m[j][j] = 1 / l[j][j];
        for (int i = j + 1; i < 6; ++i) {
            double t = 0;
            for (int k = j; k < i; ++k) t -= l[i][k] * m[k][j];
            m[i][j] = t / l[i][i];
        }
    }
    Mat6 out;
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j <= i; ++j) {
            double t = 0;
            for (int k = i; k < 6; ++k) t += m[k][i] * m[k][j];
            out(i, j) = out(j, i) = sign * t;
        }
    return out;
}

}  // namespace

int solve_box_lcp(const Eigen::MatrixXd& S, const Eigen::VectorXd& q, const Eigen::VectorXd& lo,
                  const Eigen::VectorXd& hi, Eigen::VectorXd& x, std::vector<int8_t>& state) {
    const int n = static_cast<int>(q.size());
    state.resize(static_cast<size_t>(n), 0);
    for (int i = 0; i < n; ++i) {
        if (lo[i] == hi[i]) {
            x[i] = lo[i];
            state[i] = 2;  // fixed
            continue;
        }
        if (state[i] == 2) state[i] = 0;
        x[i] = std::clamp(x[i], lo[i], hi[i]);
        if (state[i] == -1) x[i] = lo[i];
        if (state[i] == 1) x[i] = hi[i];
        if (!std::isfinite(x[i])) {  // a free row cannot sit at an infinite bound
            x[i] = 0;
            state[i] = 0;
        }
    }
    // Stationarity tolerance of the multipliers w = S x - q, in their own scale.
    const double tol = 1e-11 * (1 + q.cwiseAbs().maxCoeff());
    std::vector<int> free;
    Eigen::MatrixXd sff;
    Eigen::VectorXd rhs, xs;
    Eigen::LLT<Eigen::MatrixXd> llt;
    const int limit = 10 * n + 20;
    for (int it = 1; it <= limit; ++it) {
        free.clear();
        for (int i = 0; i < n; ++i)
            if (state[i] == 0) free.push_back(i);
        const int nf = static_cast<int>(free.size());
        if (nf > 0) {
            // Minimise over the free rows with the others held: S_FF x_F = q_F - S_FN x_N.
            sff.resize(nf, nf);
            rhs.resize(nf);
            for (int a = 0; a < nf; ++a) {
                double r = q[free[a]];
                for (int j = 0; j < n; ++j)
                    if (state[j] != 0) r -= S(free[a], j) * x[j];
                rhs[a] = r;
                for (int b = 0; b <= a; ++b) sff(a, b) = S(free[a], free[b]);
            }
            llt.compute(sff);
            xs = llt.solve(rhs);
            // Step from the feasible x toward xs as far as the box allows.
            double alpha = 1;
            int block = -1, side = 0;
            for (int a = 0; a < nf; ++a) {
                const int i = free[a];
                const double d = xs[a] - x[i];
                if (xs[a] < lo[i] && d < 0) {
                    const double t = (lo[i] - x[i]) / d;
                    if (t < alpha) alpha = t, block = i, side = -1;
                } else if (xs[a] > hi[i] && d > 0) {
                    const double t = (hi[i] - x[i]) / d;
                    if (t < alpha) alpha = t, block = i, side = 1;
                }
            }
            alpha = std::max(alpha, 0.0);
            for (int a = 0; a < nf; ++a) x[free[a]] += alpha * (xs[a] - x[free[a]]);
            if (block >= 0) {
                x[block] = side < 0 ? lo[block] : hi[block];
                state[block] = static_cast<int8_t>(side);
                continue;
            }
        }
        // Optimal on the free rows: release the held row whose multiplier has the wrong sign
        // the most (at lo w must be >= 0, at hi <= 0).
        int worst = -1;
        double worst_v = tol;
        for (int i = 0; i < n; ++i) {
            if (state[i] != -1 && state[i] != 1) continue;
            const double w = S.row(i).dot(x) - q[i];
            const double v = state[i] == -1 ? -w : w;
            if (v > worst_v) worst_v = v, worst = i;
        }
        if (worst < 0) return it;
        state[worst] = 0;
    }
    return -1;
}

struct TreeStep::Impl {
    dWorldID world;
    OdeRobot& robot;
    ContactModel& contacts;
    int nb = 0;                  // ODE bodies; body nodes 0..nb-1
    std::vector<int> joints;     // live model joints; joint node nb + k
    std::vector<int> body_parent_joint;  // per body: index into joints, -1 for the root
    std::vector<int> post;       // nodes, children before parents
    std::vector<int> parent;     // per node

    // Per body, this step.
    struct Body {
        dBodyID id;
        Vec3 x, v, w, f, t;      // position, velocities, force and torque (+ gravity, gyro)
        Mat3 inv_i, i_world;     // world inverse inertia and inertia
        double mass = 0, inv_mass = 0;
        Vec6 tmp;                // v/h + M^-1 f_e (step.cpp rhs_tmp)
    };
    std::vector<Body> bodies;

    // One constraint row: J on body 1 (and on body 2 unless b2 < 0), rhs, CFM/h and bounds.
    struct Row {
        int b1 = -1, b2 = -1;
        Vec6 j1 = Vec6::Zero(), j2 = Vec6::Zero();  // [linear; angular]
        double rhs = 0, cfm = 0, lo = -dInfinity, hi = dInfinity, lambda = 0;
        dJointFeedback* fb = nullptr;  // drive / contact feedback: written from its rows
        int point = -1;                // contact point index (normal row), -1 otherwise
        int findex = -1;               // friction row: index (into C rows) of its normal row
        double mu = 0;                 // friction row in friction-index mode: mu
    };
    // Unbounded rows of joint k (5 hinge rows, and the drive row when its bound is infinite).
    struct JointRows {
        Row rows[6];
        int m = 0;
    };
    std::vector<JointRows> erows;
    std::vector<Row> crows;      // bounded rows: stops, bounded drives, contacts

    // Block elimination of H = [M J^T; J -CFM/h] over the tree (Baraff 1996). Every node is
    // 6 x 6: a body, or a joint's unbounded rows padded to 6 with decoupled rows (J = 0,
    // pivot -1, so their multiplier is 0), which lets Eigen use fixed-size blocks throughout.
    struct Node {
        Mat6 d, dinv, hpc, l;    // pivot, its inverse, coupling H(parent, node), H_pc D^-1
        bool on_path = false;    // on a path from a bounded row's body to the root
    };
    std::vector<Node> nodes;
    int total = 0;               // rows of H: 6 per node
    Eigen::MatrixXd x;           // right-hand sides / solutions, total x columns
    std::vector<int> path_post;  // the on_path nodes, children first

    // The LCP of the bounded rows.
    std::vector<int> cbodies;    // bodies the C rows act on
    std::vector<int> cbody_slot; // per body: its slot in cbodies, -1
    Eigen::MatrixXd jc, gc, smat;  // C rows' Jacobian, G of their bodies, S
    Eigen::VectorXd q, lo, hi, lam;
    std::vector<int8_t> state;
    Eigen::VectorXd y0;          // constrained velocity change of the unbounded rows alone
    double h = 0;

    Impl(dWorldID w, OdeRobot& r, ContactModel& c) : world(w), robot(r), contacts(c) {}

    void build_tree();
    void bodies_begin();
    void joint_rows();
    void contact_rows();
    void factor();
    void solve_h(int cols, bool paths_only);
    void lcp();
    void set_friction(Row& r, const ContactModel::PointRow& pr, int normal_row);
};

void TreeStep::Impl::build_tree() {
    nb = robot.num_ode_bodies();
    body_parent_joint.assign(static_cast<size_t>(nb), -1);
    for (int j = 0; j < robot.num_joints(); ++j) {
        if (robot.rigid(j)) continue;
        const OdeRobot::JointFrames& f = robot.frames(j);
        if (body_parent_joint[f.child] >= 0)
            throw std::invalid_argument("TreeStep: a body with two parent joints (not a tree)");
        body_parent_joint[f.child] = static_cast<int>(joints.size());
        joints.push_back(j);
    }
    const int root = 0;  // the pelvis: model body 0 is the URDF root, ODE body 0
    if (body_parent_joint[root] >= 0 || static_cast<int>(joints.size()) != nb - 1)
        throw std::invalid_argument("TreeStep: the joints do not form a tree on the pelvis");
    const int nn = nb + static_cast<int>(joints.size());
    parent.assign(static_cast<size_t>(nn), -1);
    std::vector<std::vector<int>> children(static_cast<size_t>(nn));
    for (size_t k = 0; k < joints.size(); ++k) {
        const OdeRobot::JointFrames& f = robot.frames(joints[k]);
        const int jn = nb + static_cast<int>(k);
        parent[f.child] = jn;
        parent[jn] = f.parent;
        children[jn].push_back(f.child);
        children[f.parent].push_back(jn);
    }
    // Post-order by an explicit stack (children first).
    std::vector<std::pair<int, size_t>> st{{root, 0}};
    while (!st.empty()) {
        auto& [nd, i] = st.back();
        if (i < children[nd].size()) {
            const int c = children[nd][i++];
            st.push_back({c, 0});
        } else {
            post.push_back(nd);
            st.pop_back();
        }
    }
    if (static_cast<int>(post.size()) != nn)
        throw std::invalid_argument("TreeStep: a body is not connected to the pelvis");
    nodes.resize(static_cast<size_t>(nn));
    erows.resize(joints.size());
    bodies.resize(static_cast<size_t>(nb));
    cbody_slot.assign(static_cast<size_t>(nb), -1);
    for (int b = 0; b < nb; ++b) bodies[b].id = robot.ode_body(b);
}

void TreeStep::Impl::bodies_begin() {
    dVector3 g;
    dWorldGetGravity(world, g);
    for (Body& b : bodies) {
        dMass m;
        dBodyGetMass(b.id, &m);
        b.mass = m.mass;
        b.inv_mass = dRecip(m.mass);
        Mat3 ib;
        ib << m.I[0], m.I[1], m.I[2], m.I[4], m.I[5], m.I[6], m.I[8], m.I[9], m.I[10];
        const Mat3 r = rotation(b.id);
        b.x = v3(dBodyGetPosition(b.id));
        b.v = v3(dBodyGetLinearVel(b.id));
        b.w = v3(dBodyGetAngularVel(b.id));
        b.f = v3(dBodyGetForce(b.id));
        b.t = v3(dBodyGetTorque(b.id));
        b.i_world = r * ib * r.transpose();
        b.inv_i = r * ib.inverse() * r.transpose();
        if (dBodyGetGravityMode(b.id)) b.f += b.mass * Vec3(g[0], g[1], g[2]);
        if (dBodyGetGyroscopicMode(b.id)) {
            // step.cpp: the implicit gyroscopic torque of Lacoursiere (2006), "Stabilizing
            // gyroscopic forces in rigid multibody simulations", as ODE computes it.
            const Mat3& i = b.i_world;
            Vec3 l = i * b.w;
            Mat3 itild = -cross_matrix(l) * h + i;
            l /= h;
            if (std::fabs(itild.determinant()) > 0) {
                Mat3 k = i * itild.inverse();
                k.diagonal().array() -= 1;
                b.t += k * l;
            }
        }
        b.tmp.head<3>() = b.f * b.inv_mass + b.v / h;
        b.tmp.tail<3>() = b.inv_i * b.t + b.w / h;
    }
}

void TreeStep::Impl::joint_rows() {
    const double erp = dWorldGetERP(world), cfm = dWorldGetCFM(world);
    const double k = erp / h;  // getInfo2's fps * erp
    crows.clear();
    auto finish_row = [&](Row& r, double c, double row_cfm) {
        // step.cpp: rhs = c/h - J (v/h + M^-1 f_e), CFM scaled by 1/h.
        r.rhs = c / h - r.j1.dot(bodies[r.b1].tmp) - (r.b2 >= 0 ? r.j2.dot(bodies[r.b2].tmp) : 0);
        r.cfm = row_cfm / h;
    };
    for (size_t n = 0; n < joints.size(); ++n) {
        const int jt = joints[n];
        const OdeRobot::JointFrames& f = robot.frames(jt);
        const Body& b1 = bodies[f.child];
        const Body& b2 = bodies[f.parent];
        const Mat3 r1 = rotation(b1.id), r2 = rotation(b2.id);
        JointRows& jr = erows[n];
        jr.m = 0;
        // Ball rows (joint.cpp setBall): J1 = [I, -[a1]x], J2 = [-I, [a2]x],
        // c = k (a2 + x2 - a1 - x1).
        const Vec3 a1 = r1 * f.anchor1, a2 = r2 * f.anchor2;
        const Vec3 err = a2 + b2.x - a1 - b1.x;
        const Mat3 ca1 = cross_matrix(a1), ca2 = cross_matrix(a2);
        for (int i = 0; i < 3; ++i) {
            Row& r = jr.rows[jr.m++];
            r = Row{};
            r.b1 = f.child;
            r.b2 = f.parent;
            r.j1[i] = 1;
            r.j1.tail<3>() = -ca1.row(i).transpose();
            r.j2[i] = -1;
            r.j2.tail<3>() = ca2.row(i).transpose();
            finish_row(r, k * err[i], cfm);
        }
        // Alignment rows (hinge.cpp): p, q span the plane normal to ax1 (dPlaneSpace), the
        // error b = ax1 x ax2.
        const Vec3 ax1 = r1 * f.axis1, ax2 = r2 * f.axis2;
        dVector3 ax{ax1.x(), ax1.y(), ax1.z(), 0}, pv, qv;
        dPlaneSpace(ax, pv, qv);
        const Vec3 p(pv[0], pv[1], pv[2]), qq(qv[0], qv[1], qv[2]);
        const Vec3 bv = ax1.cross(ax2);
        for (const Vec3* u : {&p, &qq}) {
            Row& r = jr.rows[jr.m++];
            r = Row{};
            r.b1 = f.child;
            r.b2 = f.parent;
            r.j1.tail<3>() = *u;
            r.j2.tail<3>() = -*u;
            finish_row(r, k * bv.dot(*u), cfm);
        }
        // The stop row at a limit (hinge getInfo1 + addLimot; the hinge's own motor is off).
        const dJointID hg = robot.hinge(jt);
        const double lostop = dJointGetHingeParam(hg, dParamLoStop);
        const double histop = dJointGetHingeParam(hg, dParamHiStop);
        if ((lostop >= -M_PI || histop <= M_PI) && lostop <= histop) {
            const double angle = dJointGetHingeAngle(hg);
            int limit = 0;
            double limit_err = 0;
            if (angle <= lostop) limit = 1, limit_err = angle - lostop;
            else if (angle >= histop) limit = 2, limit_err = angle - histop;
            if (limit) {
                Row r;
                r.b1 = f.child;
                r.b2 = f.parent;
                r.j1.tail<3>() = ax1;
                r.j2.tail<3>() = -ax1;
                const double ks = dJointGetHingeParam(hg, dParamStopERP) / h;
                finish_row(r, -ks * limit_err, dJointGetHingeParam(hg, dParamStopCFM));
                if (lostop == histop) {
                    r.lo = -dInfinity, r.hi = dInfinity;
                } else if (limit == 1) {
                    r.lo = 0, r.hi = dInfinity;
                } else {
                    r.lo = -dInfinity, r.hi = 0;
                }
                if (dJointGetHingeParam(hg, dParamBounce) > 0)
                    throw std::invalid_argument("TreeStep: stop bounce is not supported");
                crows.push_back(r);
            }
        }
        // The drive: user AMotor, one axis relative to body 1 (amotor.cpp, addLimot powered).
        const dJointID dr = robot.drive(jt);
        const double fmax = dJointGetAMotorParam(dr, dParamFMax);
        if (fmax > 0) {
            Row r;
            r.b1 = f.child;
            r.b2 = f.parent;
            const Vec3 axd = r1 * f.drive_axis1;
            r.j1.tail<3>() = axd;
            r.j2.tail<3>() = -axd;
            finish_row(r, dJointGetAMotorParam(dr, dParamVel), dJointGetAMotorParam(dr, dParamCFM));
            r.lo = -fmax;
            r.hi = fmax;
            r.fb = &robot.drive_feedback(jt);
            if (std::isinf(fmax)) jr.rows[jr.m++] = r;
            else crows.push_back(r);
        }
    }
}

void TreeStep::Impl::contact_rows() {
    const double cfm = dWorldGetCFM(world);
    const double layer = dWorldGetContactSurfaceLayer(world);
    const double maxvel = dWorldGetContactMaxCorrectingVel(world);
    for (size_t i = 0; i < contacts.num_points(); ++i) {
        const ContactModel::PointRow pr = contacts.point_row(i);
        int b = -1;
        for (int k = 0; k < nb; ++k)
            if (bodies[k].id == pr.body) b = k;
        if (b < 0) throw std::runtime_error("TreeStep: contact on an unknown body");
        const Vec3 c1 = pr.pos - bodies[b].x;
        auto row = [&](const Vec3& dir, double c, double row_cfm) {
            Row r;
            r.b1 = b;
            r.j1.head<3>() = dir;
            r.j1.tail<3>() = c1.cross(dir);
            r.rhs = c / h - r.j1.dot(bodies[b].tmp);
            r.cfm = row_cfm / h;
            r.fb = &contacts.point_feedback(i);
            return r;
        };
        // contact.cpp: c = min(soft_erp/h * max(depth - layer, 0), max_vel), soft CFM.
        const double depth = std::max(pr.depth - layer, 0.0);
        const double pushout = pr.erp / h * depth;
        Row n = row(pr.n, pushout > maxvel ? maxvel : pushout, pr.cfm);
        n.lo = 0;
        n.hi = dInfinity;
        n.point = static_cast<int>(i);
        const int ni = static_cast<int>(crows.size());
        crows.push_back(n);
        for (const Vec3* t : {&pr.t1, &pr.t2}) {
            Row fr = row(*t, 0, cfm);
            set_friction(fr, pr, ni);
            crows.push_back(fr);
        }
    }
}

void TreeStep::Impl::set_friction(Row& r, const ContactModel::PointRow& pr, int normal_row) {
    if (pr.bound < 0) {  // friction index: +-mu times the normal force (dContactApprox1)
        r.findex = normal_row;
        r.mu = pr.mu;
        r.lo = -pr.mu, r.hi = pr.mu;
    } else {             // dContactMu2 with absolute bounds (0: ODE makes no friction rows)
        r.findex = -1;
        r.lo = -pr.bound, r.hi = pr.bound;
    }
}

void TreeStep::Impl::factor() {
    total = 6 * static_cast<int>(nodes.size());
    for (int b = 0; b < nb; ++b) {
        Mat6& d = nodes[b].d;
        d.setZero();
        d.topLeftCorner<3, 3>().diagonal().setConstant(bodies[b].mass);
        d.bottomRightCorner<3, 3>() = bodies[b].i_world;
    }
    for (size_t k = 0; k < joints.size(); ++k) {
        Node& nd = nodes[nb + k];
        const JointRows& jr = erows[k];
        nd.d.setZero();
        nd.d.diagonal().setConstant(-1);  // padding rows
        for (int i = 0; i < jr.m; ++i) nd.d(i, i) = -jr.rows[i].cfm;
        // The joint's child body hangs on the joint: H(joint, child) = J1.
        Node& child = nodes[robot.frames(joints[k]).child];
        child.hpc.setZero();
        for (int i = 0; i < jr.m; ++i) child.hpc.row(i) = jr.rows[i].j1.transpose();
        // The joint hangs on its parent body: H(parent, joint) = J2^T.
        nd.hpc.setZero();
        for (int i = 0; i < jr.m; ++i) nd.hpc.col(i) = jr.rows[i].j2;
    }
    for (int c : post) {
        Node& nd = nodes[c];
        // Body pivots stay positive definite, joint pivots negative definite (the KKT matrix
        // is quasi-definite): a Cholesky factor of +-D inverts either.
        nd.dinv = definite_inverse(nd.d, c < nb ? 1.0 : -1.0);
        if (parent[c] >= 0) {
            nd.l.noalias() = nd.hpc * nd.dinv;
            nodes[parent[c]].d.noalias() -= nd.l * nd.hpc.transpose();
        }
    }
}

void TreeStep::Impl::solve_h(int cols, bool paths_only) {
    // H z = x in place: forward (children first), the pivots, backward (parents first). With
    // paths_only, the right-hand side is nonzero only at bounded rows' bodies and only their
    // solution is read: the nodes off their paths to the root are skipped.
    const std::vector<int>& order = paths_only ? path_post : post;
    if (cols == 1) {  // the same with fixed-size vectors (most solves: y0 and the final one)
        for (int c : order)
            if (parent[c] >= 0)
                x.block<6, 1>(6 * parent[c], 0).noalias() -= nodes[c].l * x.block<6, 1>(6 * c, 0);
        for (int c : order) {
            const Vec6 z = nodes[c].dinv * x.block<6, 1>(6 * c, 0);
            x.block<6, 1>(6 * c, 0) = z;
        }
        for (auto it = order.rbegin(); it != order.rend(); ++it)
            if (parent[*it] >= 0)
                x.block<6, 1>(6 * *it, 0).noalias() -=
                    nodes[*it].l.transpose() * x.block<6, 1>(6 * parent[*it], 0);
        return;
    }
    for (int c : order) {
        const int p = parent[c];
        if (p < 0) continue;
        x.middleRows<6>(6 * p).leftCols(cols).noalias() -=
            nodes[c].l * x.middleRows<6>(6 * c).leftCols(cols);
    }
    for (int c : order) {
        auto blk = x.middleRows<6>(6 * c).leftCols(cols);
        blk = (nodes[c].dinv * blk).eval();
    }
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int p = parent[*it];
        if (p < 0) continue;
        x.middleRows<6>(6 * *it).leftCols(cols).noalias() -=
            nodes[*it].l.transpose() * x.middleRows<6>(6 * p).leftCols(cols);
    }
}

void TreeStep::Impl::lcp() {
    const int nc = static_cast<int>(crows.size());
    for (int b : cbodies) cbody_slot[b] = -1;
    cbodies.clear();
    for (const Row& r : crows)
        for (int b : {r.b1, r.b2})
            if (b >= 0 && cbody_slot[b] < 0) {
                cbody_slot[b] = static_cast<int>(cbodies.size());
                cbodies.push_back(b);
            }
    const int nbc = static_cast<int>(cbodies.size());
    // The unbounded rows' right-hand side alone (y0: their velocity change at the C bodies).
    const int cols = std::max(6 * nbc, 1);
    if (x.rows() != total || x.cols() != cols) x.resize(total, cols);
    for (int n : post) x.block<6, 1>(6 * n, 0).setZero();
    for (size_t k = 0; k < joints.size(); ++k) {
        const JointRows& jr = erows[k];
        for (int i = 0; i < jr.m; ++i) x(6 * (nb + static_cast<int>(k)) + i, 0) = -jr.rows[i].rhs;
    }
    solve_h(1, false);
    y0.resize(6 * nbc);
    for (int c = 0; c < nbc; ++c) y0.segment<6>(6 * c) = x.block<6, 1>(6 * cbodies[c], 0);
    // 6 unit forces per C body: G = H^-1's body blocks, on the paths from them to the pelvis.
    for (Node& nd : nodes) nd.on_path = false;
    for (int b : cbodies)
        for (int n = b; n >= 0 && !nodes[n].on_path; n = parent[n]) nodes[n].on_path = true;
    path_post.clear();
    for (int n : post)
        if (nodes[n].on_path) path_post.push_back(n);
    for (int n : path_post) x.middleRows<6>(6 * n).leftCols(6 * nbc).setZero();
    for (int c = 0; c < nbc; ++c) x.block<6, 6>(6 * cbodies[c], 6 * c).setIdentity();
    if (nbc > 0) solve_h(6 * nbc, true);
    gc.resize(6 * nbc, 6 * nbc);
    for (int c = 0; c < nbc; ++c)
        gc.middleRows<6>(6 * c) = x.block(6 * cbodies[c], 0, 6, 6 * nbc);
    jc.setZero(nc, 6 * nbc);
    for (int i = 0; i < nc; ++i) {
        const Row& r = crows[i];
        jc.block(i, 6 * cbody_slot[r.b1], 1, 6) += r.j1.transpose();
        if (r.b2 >= 0) jc.block(i, 6 * cbody_slot[r.b2], 1, 6) += r.j2.transpose();
    }
    smat.noalias() = jc * gc * jc.transpose();
    q.resize(nc);
    for (int i = 0; i < nc; ++i) {
        smat(i, i) += crows[i].cfm;
        q[i] = crows[i].rhs;
    }
    q.noalias() += jc * y0;
    lam.setZero(nc);
    state.assign(static_cast<size_t>(nc), 0);
}

TreeStep::TreeStep(dWorldID world, OdeRobot& robot, ContactModel& contacts)
    : p_(new Impl(world, robot, contacts)) {
    p_->build_tree();
}

TreeStep::~TreeStep() { delete p_; }

void TreeStep::begin(double h) {
    Impl& s = *p_;
    s.h = h;
    s.bodies_begin();
    s.joint_rows();
    s.contact_rows();
    s.factor();
    s.lcp();
    nc_ = static_cast<int>(s.crows.size());
}

void TreeStep::update_friction_bounds() {
    Impl& s = *p_;
    for (size_t i = 0; i < s.crows.size(); ++i) {
        const Impl::Row& n = s.crows[i];
        if (n.point < 0) continue;
        const ContactModel::PointRow pr = s.contacts.point_row(static_cast<size_t>(n.point));
        s.set_friction(s.crows[i + 1], pr, static_cast<int>(i));
        s.set_friction(s.crows[i + 2], pr, static_cast<int>(i));
    }
}

void TreeStep::solve() {
    Impl& s = *p_;
    const int nc = nc_;
    s.lo.resize(nc);
    s.hi.resize(nc);
    bool findex = false;
    for (int i = 0; i < nc; ++i) {
        const Impl::Row& r = s.crows[i];
        s.lo[i] = r.lo;
        s.hi[i] = r.hi;
        if (r.findex >= 0) {
            findex = true;
            s.lo[i] = s.hi[i] = 0;  // first: the normal forces without friction
        }
    }
    auto run = [&] {
        const int it = solve_box_lcp(s.smat, s.q, s.lo, s.hi, s.lam, s.state);
        if (it < 0) ++lcp_failures_;
        else lcp_iterations_ += static_cast<uint64_t>(it);
    };
    if (nc > 0) {
        if (findex) {
            run();
            for (int i = 0; i < nc; ++i) {
                const Impl::Row& r = s.crows[i];
                if (r.findex < 0) continue;
                const double b = std::fabs(r.mu * s.lam[r.findex]);
                s.lo[i] = -b;
                s.hi[i] = b;
                if (b > 0 && s.state[i] == 2) s.state[i] = 0;
            }
        }
        run();
    }
    // The unbounded rows' forces with these: H z = [-J_C^T lambda_C; -r_E].
    for (int n : s.post) s.x.block<6, 1>(6 * n, 0).setZero();
    for (int i = 0; i < nc; ++i) {
        const Impl::Row& r = s.crows[i];
        s.x.block<6, 1>(6 * r.b1, 0) -= r.j1 * s.lam[i];
        if (r.b2 >= 0) s.x.block<6, 1>(6 * r.b2, 0) -= r.j2 * s.lam[i];
    }
    for (size_t k = 0; k < s.joints.size(); ++k) {
        const Impl::JointRows& jr = s.erows[k];
        const int off = 6 * (s.nb + static_cast<int>(k));
        for (int i = 0; i < jr.m; ++i) s.x(off + i, 0) = -jr.rows[i].rhs;
    }
    s.solve_h(1, false);
    for (size_t k = 0; k < s.joints.size(); ++k) {
        Impl::JointRows& jr = s.erows[k];
        const int off = 6 * (s.nb + static_cast<int>(k));
        for (int i = 0; i < jr.m; ++i) jr.rows[i].lambda = s.x(off + i, 0);
    }
    for (int i = 0; i < nc; ++i) s.crows[i].lambda = s.lam[i];
    // Feedback as step.cpp writes it: J1^T lambda (and J2^T lambda) over the joint's rows.
    auto clear = [](dJointFeedback* fb) {
        if (!fb) return;
        for (int k = 0; k < 4; ++k) fb->f1[k] = fb->t1[k] = fb->f2[k] = fb->t2[k] = 0;
    };
    auto add = [](const Impl::Row& r) {
        if (!r.fb) return;
        for (int k = 0; k < 3; ++k) {
            r.fb->f1[k] += r.j1[k] * r.lambda;
            r.fb->t1[k] += r.j1[3 + k] * r.lambda;
            if (r.b2 >= 0) {
                r.fb->f2[k] += r.j2[k] * r.lambda;
                r.fb->t2[k] += r.j2[3 + k] * r.lambda;
            }
        }
    };
    for (const Impl::JointRows& jr : s.erows)
        for (int i = 0; i < jr.m; ++i) clear(jr.rows[i].fb);
    for (const Impl::Row& r : s.crows) clear(r.fb);
    for (const Impl::JointRows& jr : s.erows)
        for (int i = 0; i < jr.m; ++i) add(jr.rows[i]);
    for (const Impl::Row& r : s.crows) add(r);
}

void TreeStep::finish() {
    Impl& s = *p_;
    std::vector<Vec6> fc(static_cast<size_t>(s.nb), Vec6::Zero());
    auto add = [&](const Impl::Row& r) {
        fc[r.b1] += r.j1 * r.lambda;
        if (r.b2 >= 0) fc[r.b2] += r.j2 * r.lambda;
    };
    for (const Impl::JointRows& jr : s.erows)
        for (int i = 0; i < jr.m; ++i) add(jr.rows[i]);
    for (const Impl::Row& r : s.crows) add(r);
    for (int i = 0; i < s.nb; ++i) {
        Impl::Body& b = s.bodies[i];
        // step.cpp stage 4: v += h M^-1 (f_c + f_e), then dxStepBody (util.cpp).
        const Vec3 v = b.v + (fc[i].head<3>() + b.f) * (s.h * b.inv_mass);
        const Vec3 w = b.w + b.inv_i * ((fc[i].tail<3>() + b.t) * s.h);
        const Vec3 x = b.x + s.h * v;
        const dReal* q0 = dBodyGetQuaternion(b.id);
        dQuaternion q = {q0[0], q0[1], q0[2], q0[3]}, dq;
        const dVector3 wv = {w.x(), w.y(), w.z(), 0};
        dDQfromW(dq, wv, q);
        for (int k = 0; k < 4; ++k) q[k] += s.h * dq[k];
        dNormalize4(q);
        dBodySetPosition(b.id, x.x(), x.y(), x.z());
        dBodySetQuaternion(b.id, q);
        dBodySetLinearVel(b.id, v.x(), v.y(), v.z());
        dBodySetAngularVel(b.id, w.x(), w.y(), w.z());
        dBodySetForce(b.id, 0, 0, 0);
        dBodySetTorque(b.id, 0, 0, 0);
    }
}

}  // namespace wb::sim
