// contact.cpp - floor/wall planes, robot shapes, contact joints with feedback.
#include "wb/sim/contact.hpp"

#include <cmath>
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

WallPlane wall_plane(const WallConfig& w, const Eigen::Vector3d& shoulder) {
    const double s = std::sqrt(1 + w.incline * w.incline);
    const Eigen::Vector3d n(-1 / s, 0, w.incline / s);
    // A point on the wall: at shoulder height, rho ahead of the shoulder axis.
    const Eigen::Vector3d p0 = shoulder + Eigen::Vector3d(w.distance, 0, 0);
    return {n, n.dot(p0)};
}

ContactModel::ContactModel(dWorldID world, const ContactConfig& contact, const WallConfig& wall,
                           const Eigen::Vector3d& shoulder, double step)
    : world_(world), group_(dJointGroupCreate(0)), wall_(wall_plane(wall, shoulder)),
      max_points_(contact.max_points) {
    const ErpCfm s = erp_cfm(contact.stiffness, contact.damping, step);
    floor_surface_ = surface(contact.floor_friction, s);
    wall_surface_ = surface(wall.friction, s);
    floor_ = dCreatePlane(0, 0, 0, 1, 0);
    if (wall.enabled)
        wall_geom_ = dCreatePlane(0, wall_.normal.x(), wall_.normal.y(), wall_.normal.z(),
                                  wall_.offset);
    feedback_.resize(kMaxShapes * 2 * static_cast<size_t>(max_points_));
    records_.resize(feedback_.size());
    scratch_.resize(static_cast<size_t>(max_points_));
}

ContactModel::~ContactModel() {
    dJointGroupDestroy(group_);
    for (const Shape& s : shapes_) dGeomDestroy(s.geom);
    dGeomDestroy(floor_);
    if (wall_geom_) dGeomDestroy(wall_geom_);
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
    std::vector<dContactGeom>& pts = scratch_;
    const struct {
        dGeomID g;
        Surface s;
        const dSurfaceParameters* p;
    } env[2] = {{floor_, Surface::Floor, &floor_surface_}, {wall_geom_, Surface::Wall, &wall_surface_}};
    for (const Shape& sh : shapes_) {
        for (const auto& e : env) {
            if (!e.g) continue;
            const int n = dCollide(sh.geom, e.g, max_points_, pts.data(), sizeof(dContactGeom));
            for (int i = 0; i < n; ++i) {
                if (used_ >= feedback_.size()) throw std::runtime_error("contact storage full");
                dContact c{};
                c.surface = *e.p;
                c.geom = pts[i];
                dJointID j = dJointCreateContact(world_, group_, &c);
                // Body 1 is the robot's (geom order of dCollide): feedback f1 is on the robot.
                dJointAttach(j, dGeomGetBody(sh.geom), nullptr);
                dJointSetFeedback(j, &feedback_[used_]);
                records_[used_] = {sh.part, e.s};
                ++used_;
            }
        }
    }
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
        }
    }
    return f;
}

}  // namespace wb::sim
