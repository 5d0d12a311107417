// contact.cpp - floor/wall planes, robot shapes, contact joints with feedback.
#include "wb/sim/contact.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "wb/sim/implicit_drive.hpp"

namespace wb::sim {

namespace {

// Room for every shape touching both surfaces with all its points; overflow is a hard error
// (never silently drop a contact).
constexpr size_t kMaxShapes = 16;

dSurfaceParameters surface(double mu, const ErpCfm& s) {
    dSurfaceParameters p{};
    p.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
    p.mu = mu;
    p.soft_erp = s.erp;
    p.soft_cfm = s.cfm;
    return p;
}

}  // namespace

WallPlane wall_plane(const WallConfig& w, const Eigen::Vector3d& origin) {
    const double s = std::sqrt(1 + w.incline * w.incline);
    const Eigen::Vector3d nh(std::cos(w.yaw), std::sin(w.yaw), 0);
    // n = (mu z - n_h) / s, written so that yaw 0 gives exactly (-1/s, +0, mu/s), the
    // pre-yaw wall's normal bit for bit (0 - 0 is +0; -n_h.y would be -0).
    const Eigen::Vector3d n = (Eigen::Vector3d(0, 0, w.incline) - nh) / s;
    // A point on the wall: at O's height, rho from O along n_h (the plane's definition at
    // p_z = O_z).
    const Eigen::Vector3d p0 = origin + w.distance * nh;
    return {n, n.dot(p0)};
}

std::vector<WallConfig> scenario_walls(const ScenarioConfig& c) {
    std::vector<WallConfig> w{c.wall};
    w.insert(w.end(), c.extra_walls.begin(), c.extra_walls.end());
    return w;
}

std::string wall_name(size_t index) {
    return index == 0 ? "wall" : "extra_walls[" + std::to_string(index - 1) + "]";
}

void check_walls(const ScenarioConfig& c) {
    if (c.extra_walls.size() > static_cast<size_t>(kMaxExtraWalls))
        throw std::invalid_argument("extra_walls: " + std::to_string(c.extra_walls.size()) +
                                    " walls, at most " + std::to_string(kMaxExtraWalls));
    const std::vector<WallConfig> walls = scenario_walls(c);
    for (size_t k = 0; k < walls.size(); ++k) {
        const WallConfig& w = walls[k];
        if (k > 0 && !w.enabled)  // trial_config_t carries no flag for them
            throw std::invalid_argument(wall_name(k) +
                                        ".enabled: an extra wall is always there; leave it out");
        if (!w.enabled) continue;
        auto bad = [&](const char* field, double v, const char* range) {
            char b[64];
            std::snprintf(b, sizeof b, "%.17g", v);
            throw std::invalid_argument(wall_name(k) + "." + field + ": " + b +
                                        " is out of range; expected " + range);
        };
        if (!(std::isfinite(w.distance) && w.distance > 0)) bad("distance", w.distance, "> 0 [m]");
        if (!(std::fabs(w.incline) <= 1)) bad("incline", w.incline, "in [-1, 1]");
        if (!(w.friction >= 0 && w.friction <= 2)) bad("friction", w.friction, "in [0, 2]");
        if (!(std::fabs(w.yaw) <= M_PI)) bad("yaw", w.yaw, "in [-pi, pi] [rad]");
    }
}

ContactModel::ContactModel(dWorldID world, const ContactConfig& contact,
                           const std::vector<WallConfig>& walls, const Eigen::Vector3d& origin,
                           double step)
    : world_(world), group_(dJointGroupCreate(0)), max_points_(contact.max_points) {
    if (walls.size() > static_cast<size_t>(kMaxWalls))
        throw std::invalid_argument("ContactModel: " + std::to_string(walls.size()) +
                                    " walls, at most " + std::to_string(kMaxWalls));
    const ErpCfm s = erp_cfm(contact.stiffness, contact.damping, step);
    floor_ = dCreatePlane(0, 0, 0, 1, 0);
    env_.push_back({floor_, Surface::Floor, -1, surface(contact.floor_friction, s)});
    for (size_t k = 0; k < walls.size(); ++k) {
        Wall w{wall_plane(walls[k], origin), nullptr};
        if (walls[k].enabled) {
            w.geom = dCreatePlane(0, w.plane.normal.x(), w.plane.normal.y(), w.plane.normal.z(),
                                  w.plane.offset);
            env_.push_back({w.geom, Surface::Wall, static_cast<int>(k),
                            surface(walls[k].friction, s)});
        }
        walls_.push_back(w);
    }
    // Every shape touching every surface with all its points.
    feedback_.resize(kMaxShapes * env_.size() * static_cast<size_t>(max_points_));
    records_.resize(feedback_.size());
    scratch_.resize(static_cast<size_t>(max_points_));
}

ContactModel::~ContactModel() {
    dJointGroupDestroy(group_);
    for (const Shape& s : shapes_) dGeomDestroy(s.geom);
    for (const Env& e : env_) dGeomDestroy(e.geom);
}

void ContactModel::check_clear_of_walls() const {
    std::vector<dContactGeom> pts(static_cast<size_t>(max_points_));
    for (const Env& e : env_) {
        if (e.surface != Surface::Wall) continue;
        for (const Shape& sh : shapes_) {
            const int n = dCollide(sh.geom, e.geom, max_points_, pts.data(), sizeof(dContactGeom));
            double depth = 0;
            for (int i = 0; i < n; ++i) depth = std::max(depth, pts[i].depth);
            if (depth > 0) {
                char b[32];
                std::snprintf(b, sizeof b, "%.4g", depth);
                throw std::invalid_argument(wall_name(static_cast<size_t>(e.wall)) +
                                            " cuts the robot's initial stance: shape " + sh.name +
                                            " is " + b + " m inside it");
            }
        }
    }
}

void ContactModel::add(const std::string& name, Part part, dGeomID g, dBodyID body,
                       const Eigen::Isometry3d& link_in_body, const Eigen::Vector3d& pos) {
    if (shapes_.size() >= kMaxShapes) throw std::runtime_error("too many collision shapes");
    dGeomSetBody(g, body);
    // Offsets are relative to the ODE body frame (origin at the body COM).
    const Eigen::Vector3d o = link_in_body * pos;
    dGeomSetOffsetPosition(g, o.x(), o.y(), o.z());
    const Eigen::Matrix3d& r = link_in_body.linear();
    if (!r.isIdentity(1e-15)) {
        dMatrix3 m = {r(0, 0), r(0, 1), r(0, 2), 0, r(1, 0), r(1, 1), r(1, 2), 0,
                      r(2, 0), r(2, 1), r(2, 2), 0};
        dGeomSetOffsetRotation(g, m);
    }
    shapes_.push_back({name, part, g});
}

void ContactModel::add_box(const std::string& name, Part part, dBodyID body,
                           const Eigen::Isometry3d& link_in_body, const Eigen::Vector3d& pos,
                           const Eigen::Vector3d& size) {
    add(name, part, dCreateBox(0, size.x(), size.y(), size.z()), body, link_in_body, pos);
}

void ContactModel::add_capsule(const std::string& name, Part part, dBodyID body,
                               const Eigen::Isometry3d& link_in_body, const Eigen::Vector3d& pos,
                               double radius, double length) {
    add(name, part, dCreateCapsule(0, radius, length), body, link_in_body, pos);
}

void ContactModel::add_sphere(const std::string& name, Part part, dBodyID body,
                              const Eigen::Isometry3d& link_in_body, const Eigen::Vector3d& pos,
                              double radius) {
    add(name, part, dCreateSphere(0, radius), body, link_in_body, pos);
}

void ContactModel::collide() {
    dJointGroupEmpty(group_);
    used_ = 0;
    redos_ = 0;
    lowered_ = 0;
    std::vector<dContactGeom>& pts = scratch_;
    for (const Shape& sh : shapes_) {
        for (size_t ei = 0; ei < env_.size(); ++ei) {
            const Env& e = env_[ei];
            const int n = dCollide(sh.geom, e.geom, max_points_, pts.data(), sizeof(dContactGeom));
            for (int i = 0; i < n; ++i) {
                if (used_ >= feedback_.size()) throw std::runtime_error("contact storage full");
                Record& r = records_[used_];
                r.part = sh.part;
                r.surface = e.surface;
                r.env = static_cast<int>(ei);
                r.body = dGeomGetBody(sh.geom);
                r.geom = pts[i];
                r.mu = e.params.mu;
                // dCollide(shape, plane): the normal is the plane's, pointing into the shape.
                r.n = Eigen::Vector3d(pts[i].normal[0], pts[i].normal[1], pts[i].normal[2]);
                // Pyramid axes: t1 = world z in the surface plane (up the wall, in the vertical
                // plane of its normal) for a wall, world x for the floor; t2 = n x t1 as ODE
                // builds it from fdir1. Each wall's points share its t1, t2.
                const Eigen::Vector3d up = e.surface == Surface::Wall ? Eigen::Vector3d::UnitZ()
                                                                 : Eigen::Vector3d::UnitX();
                r.t1 = (up - up.dot(r.n) * r.n).normalized();
                r.t2 = r.n.cross(r.t1);
                r.bound = r.prev_bound = -1;
                if (ode_joints_) create_joint(used_);
                ++used_;
            }
        }
    }
}

void ContactModel::create_joint(size_t i) {
    const Record& r = records_[i];
    const dSurfaceParameters& base = env_[static_cast<size_t>(r.env)].params;
    dContact c{};
    c.surface = base;
    c.surface.mode |= dContactFDir1;
    if (r.bound >= 0) {
        // Absolute bounds on both friction rows (no friction index): |f.t1|, |f.t2| <= bound.
        c.surface.mode = (c.surface.mode & ~dContactApprox1) | dContactMu2;
        c.surface.mu = r.bound;
        c.surface.mu2 = r.bound;
    }
    c.geom = r.geom;
    for (int k = 0; k < 3; ++k) c.fdir1[k] = r.t1[k];
    dJointID j = dJointCreateContact(world_, group_, &c);
    // Body 1 is the robot's (geom order of dCollide): feedback f1 is on the robot.
    dJointAttach(j, r.body, nullptr);
    dJointSetFeedback(j, &feedback_[i]);
}

ContactModel::PointRow ContactModel::point_row(size_t i) const {
    const Record& r = records_[i];
    const dSurfaceParameters& s = env_[static_cast<size_t>(r.env)].params;
    const Eigen::Vector3d pos(r.geom.pos[0], r.geom.pos[1], r.geom.pos[2]);
    return {r.body, pos, r.n, r.t1, r.t2, r.geom.depth, r.mu, r.bound, s.soft_erp, s.soft_cfm};
}

ContactModel::PointForce ContactModel::point_force(size_t i) const {
    const dJointFeedback& b = feedback_[i];
    const Record& r = records_[i];
    const Eigen::Vector3d f(b.f1[0], b.f1[1], b.f1[2]);
    return {f.dot(r.n), f.dot(r.t1), f.dot(r.t2)};
}

namespace {

// Tolerance of the friction check and of the fixed point's stop: 0.1% of the pyramid's bound
// (plus 1 uN). The LCP clamps each row exactly, so a converged point is inside to round-off; the
// iteration stops once every point is within this of its pyramid.
double friction_tol(double cap) { return 1e-6 + 1e-3 * cap; }

}  // namespace

bool ContactModel::outside(size_t i) const {
    const PointForce p = point_force(i);
    const double cap = records_[i].mu * std::max(p.fn, 0.0);
    return std::max(std::fabs(p.f1), std::fabs(p.f2)) > cap + friction_tol(cap);
}

bool ContactModel::friction_admissible() const {
    for (size_t i = 0; i < used_; ++i)
        if (outside(i)) return false;
    return true;
}

bool ContactModel::friction_converged() const {
    for (size_t i = 0; i < used_; ++i) {
        const PointForce p = point_force(i);
        const Record& r = records_[i];
        const double cap = r.mu * std::max(p.fn, 0.0);
        const double ft = std::max(std::fabs(p.f1), std::fabs(p.f2));
        if (outside(i)) return false;  // outside the pyramid
        // Sliding at an absolute bound well below mu f.n: Coulomb friction would be larger.
        if (r.bound >= 0 && ft >= r.bound - friction_tol(r.bound) && r.bound < 0.98 * cap)
            return false;
    }
    return true;
}

void ContactModel::use_solved_normals() {
    // The fixed point b = g(b), g(b) = mu f.n(b), per point. The first update takes b = g from
    // the friction-index solve; later ones take the secant root of b = g(b) through the last two
    // (b, g) pairs, which for one contact (g linear in b) is the fixed point itself. When friction
    // unloads the normal force (g decreasing in b), the root lies between b and g(b), so the step
    // is kept there; a plain update b = g would oscillate once the unloading per unit of friction
    // times mu exceeds 1 (a foot tipping on its heel edge).
    std::vector<double> bound(used_);
    for (size_t i = 0; i < used_; ++i) {
        Record& r = records_[i];
        const double g = r.mu * std::max(point_force(i).fn, 0.0);
        const double b = r.bound;
        double next = g;
        if (b >= 0 && r.prev_bound >= 0 && std::fabs(b - r.prev_bound) > 1e-12 * (1 + b)) {
            const double slope = (g - r.prev_g) / (b - r.prev_bound);
            if (slope < 1) next = b + (g - b) / (1 - slope);
            if (slope < 0) next = std::clamp(next, std::min(b, g), std::max(b, g));
        }
        r.prev_bound = b;
        r.prev_g = g;
        bound[i] = std::max(next, 0.0);
    }
    for (size_t i = 0; i < used_; ++i) records_[i].bound = bound[i];
    recreate_joints();
}

void ContactModel::recreate_joints() {
    if (ode_joints_) {
        dJointGroupEmpty(group_);
        for (size_t i = 0; i < used_; ++i) create_joint(i);
    }
    ++redos_;
}

void ContactModel::lower_bounds(bool zero_outside) {
    // Why (README "Friction"; measured on the trial pushed 160 N on the right shoulder, hands
    // on the wall, 16 of its steps at 2.770-2.799 s stopping at the cap, 11 with a point
    // outside): (a) where the friction presses a contact into its surface (a hand on the wall
    // whose friction's moment loads it), g(b) = mu f.n(b) rises with slope 0.987 while the point
    // slides on both pyramid rows and is flat once it sticks; the secant through two sliding
    // pairs jumps past the kink (to 1415, 1952, 1021 N for a cap of 298-304 N), the next one
    // lands back 20-40 N above the last sliding bound, and the 16th solve left the hand at a
    // bound of 1025 N, 429 N of friction on 304 N of mu f.n; (b) the per-point secants of coupled
    // points (a foot on the floor and the hands, through the body) take their slopes from pairs
    // where every bound moved and oscillate: the foot ended 0.1-0.7% outside. Only an outside
    // point's bound is lowered, to the secant root of g(b) = b + m (m half the pyramid's
    // tolerance: inside by m where g is linear), clamped to [0, min(b, g)]: a bound its last
    // normal force carries, never raised (after the jump of (a) the secant through the last
    // sliding and the sticking pair: 219 N). Where coupling still leaves a point outside after
    // kProjections lowerings its friction is dropped for the step (bound 0 is always inside).
    // The step ends admissible, its sliding points at or short of their face (friction_converged's
    // 2% may not hold: counted in ContactForces::friction_lowered), the forces reported those of
    // this last solve. Measured on that trial: each such step took one lowering; the sliding
    // points ended at 0.88-1.00 of their face.
    for (size_t i = 0; i < used_; ++i) {
        Record& r = records_[i];
        if (!outside(i)) continue;  // inside: its bound stays
        const double g = r.mu * std::max(point_force(i).fn, 0.0);
        const double b = r.bound < 0 ? g : r.bound;
        // The secant root of g(b) = b + m, m half the pyramid's tolerance (inside by m where g
        // is linear), from the last two pairs; within [0, min(b, g)]: never raised.
        const double m = 0.5 * friction_tol(g);
        double next = g - m;
        if (r.prev_bound >= 0 && std::fabs(b - r.prev_bound) > 1e-12 * (1 + b)) {
            const double slope = (g - r.prev_g) / (b - r.prev_bound);
            if (slope < 1) next = b + (g - b - m) / (1 - slope);
        }
        r.prev_bound = b;
        r.prev_g = g;
        r.bound = zero_outside ? 0.0 : std::clamp(next, 0.0, std::min(b, g));
    }
    ++lowered_;
    recreate_joints();
}

ContactForces ContactModel::forces() const {
    ContactForces f;
    for (size_t i = 0; i < used_; ++i) {
        const dJointFeedback& b = feedback_[i];
        const int p = static_cast<int>(records_[i].part);
        const Eigen::Vector3d v(b.f1[0], b.f1[1], b.f1[2]);
        if (records_[i].surface == Surface::Floor) {
            f.floor[p] += v;
            ++f.floor_points[p];
        } else {
            f.wall[p] += v;
            ++f.wall_points[p];
            const size_t k = static_cast<size_t>(env_[static_cast<size_t>(records_[i].env)].wall);
            f.by_wall[k][p] += v;
            ++f.by_wall_points[k][p];
        }
        const PointForce pf = point_force(i);
        const double cap = records_[i].mu * std::max(pf.fn, 0.0);
        const double ft = std::max(std::fabs(pf.f1), std::fabs(pf.f2));
        if (ft > cap + friction_tol(cap)) ++f.friction_violations;
        if (cap > 0) f.max_friction_ratio = std::max(f.max_friction_ratio, ft / cap);
    }
    f.friction_redos = redos_;
    f.friction_lowered = lowered_;
    return f;
}

}  // namespace wb::sim
