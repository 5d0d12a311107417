// test_sim_walls.cpp - walls at any yaw and more than one wall (config.hpp WallConfig,
// contact.hpp wall_plane, host_sim/sim/README.md "Walls"): a wall is the plane
// n_h . (p - O) = rho + mu (p_z - O_z), n_h = (cos yaw, sin yaw, 0), O the mid-shoulder point at
// the start. The robot (arms held hanging by the PD stand-in) pushed along a yawed wall's normal
// meets that wall; pushed sideways it meets a side wall where the plane is; every wall contact
// lies on its wall's plane, along its normal, with its friction inside that wall's own pyramid;
// yaw 0 is the pre-yaw wall bit for bit; walls that cut the initial stance or are out of range
// are refused, naming the wall.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "check.hpp"
#include "wb/sim/pd_standin.hpp"
#include "wb/sim/simulator.hpp"

using namespace wb::sim;

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d horizontal_normal(const WallConfig& w) {
    return {std::cos(w.yaw), std::sin(w.yaw), 0};
}

// What a run saw of the walls, checked every step.
struct WallRun {
    FallStatus fall;
    int steps = 0;
    int violations = 0;           // ContactForces::friction_violations, summed
    int points_off_plane = 0;     // wall points not on their wall's plane (within their depth)
    int normals_off = 0;          // wall points whose normal is not their wall's
    int axes_off = 0;             // t1 not up the wall in the plane of n and z, t2 != n x t1
    int outside = 0;              // points outside their own wall's pyramid (own mu, own axes)
    int wrong_mu = 0;             // points whose mu is not their wall's friction
    int part_force_outside = 0;   // a part's summed force on one wall outside that wall's pyramid
    int part_force_backward = 0;  // ... or not pushing the robot back (f . n_h > 0)
    int sum_off = 0;              // ContactForces::wall (robot_state_t's) != the sum over walls
    std::array<int, kMaxWalls> points_on{};  // wall points seen on each wall over the run
    Eigen::Vector3d last_trunk = Eigen::Vector3d::Zero();  // the walls' force on the trunk
                                                           // at the last step (summed)
    // The first step with a point on wall `watch`: its part, the point and the time.
    double first_time = -1;
    Part first_part = Part::Arm;
    Eigen::Vector3d first_point = Eigen::Vector3d::Zero();
    int first_points = 0;
};

// Tolerance of the pyramid checks, contact.cpp's friction_tol: 0.1% of the bound + 1 uN.
double tol(double cap) { return 1e-6 + 1e-3 * cap; }

WallRun run(const ScenarioConfig& c, double seconds, int watch) {
    Simulator sim(c);
    PdStandIn arms(c.sea, 20.0, 1.0, c.step);
    const std::vector<WallConfig> walls = scenario_walls(c);
    WallRun r;
    while (sim.time() < seconds - 1e-9 && !sim.fall().fallen) {
        arms.step(sim);
        sim.step();
        ++r.steps;
        const ContactModel& cm = sim.contacts();
        const ContactForces f = sim.truth().contacts;
        r.violations += f.friction_violations;
        for (size_t i = 0; i < cm.num_points(); ++i) {
            const int k = cm.point_wall(i);
            if (k < 0) continue;
            const WallPlane& pl = cm.wall(static_cast<size_t>(k));
            const ContactModel::PointRow pr = cm.point_row(i);
            // ODE's plane contact: the shape's deepest point, depth inside the plane.
            if (std::fabs(pl.normal.dot(pr.pos) - pl.offset + pr.depth) > 1e-9) ++r.points_off_plane;
            if ((pr.n - pl.normal).norm() > 1e-12) ++r.normals_off;
            const Eigen::Vector3d th = Eigen::Vector3d::UnitZ().cross(pl.normal);  // along the wall
            if (std::fabs(pr.t1.dot(pr.n)) > 1e-12 || std::fabs(pr.t1.dot(th)) > 1e-12 ||
                pr.t1.z() <= 0 || (pr.t2 - pr.n.cross(pr.t1)).norm() > 1e-12)
                ++r.axes_off;
            if (pr.mu != walls[static_cast<size_t>(k)].friction) ++r.wrong_mu;
            const dJointFeedback& fb = cm.point_feedback(i);
            const Eigen::Vector3d fi(fb.f1[0], fb.f1[1], fb.f1[2]);
            const double cap = pr.mu * std::max(fi.dot(pr.n), 0.0);
            if (std::max(std::fabs(fi.dot(pr.t1)), std::fabs(fi.dot(pr.t2))) > cap + tol(cap))
                ++r.outside;
            if (k == watch && r.first_time < 0) {
                r.first_time = sim.time();
                r.first_part = cm.point_part(i);
                r.first_point = pr.pos;
            }
        }
        // Per part and wall: all of a wall's points share its pyramid axes, so their sum lies in
        // that pyramid too, and it pushes the robot back from the wall (against n_h).
        for (size_t k = 0; k < walls.size(); ++k) {
            const WallPlane& pl = cm.wall(k);
            const Eigen::Vector3d t1 =
                (Eigen::Vector3d::UnitZ() - pl.normal.z() * pl.normal).normalized();
            const Eigen::Vector3d t2 = pl.normal.cross(t1);
            for (int p = 0; p < kNumParts; ++p) {
                if (f.by_wall_points[k][p] == 0) continue;
                const Eigen::Vector3d& fp = f.by_wall[k][p];
                const double cap = walls[k].friction * fp.dot(pl.normal);
                const double t = std::max(std::fabs(fp.dot(t1)), std::fabs(fp.dot(t2)));
                if (t > cap + f.by_wall_points[k][p] * tol(cap)) ++r.part_force_outside;
                if (fp.dot(horizontal_normal(walls[k])) > 1e-9) ++r.part_force_backward;
            }
        }
        for (int p = 0; p < kNumParts; ++p) {
            Eigen::Vector3d sum = Eigen::Vector3d::Zero();
            for (size_t k = 0; k < walls.size(); ++k) {
                sum += f.by_wall[k][p];
                r.points_on[k] += f.by_wall_points[k][p];
            }
            if ((sum - f.wall[p]).norm() > 1e-9 * (1 + f.wall[p].norm())) ++r.sum_off;
        }
        r.last_trunk = f.wall[static_cast<int>(Part::Trunk)];
        if (watch >= 0 && r.first_time == sim.time()) {
            for (int p = 0; p < kNumParts; ++p) r.first_points += f.by_wall_points[watch][p];
        }
    }
    r.fall = sim.fall();
    std::printf("  %d steps, fall %d (%s at %.3f s); first contact on wall %d at %.3f s, part %d, "
                "point (%.4f, %.4f, %.4f); violations %d, off plane %d, normals %d, axes %d, "
                "outside %d, mu %d, part outside %d, part backward %d, sum %d; points per wall "
                "%d %d\n",
                r.steps, r.fall.fallen, r.fall.reason.c_str(), r.fall.time, watch, r.first_time,
                static_cast<int>(r.first_part), r.first_point.x(), r.first_point.y(),
                r.first_point.z(), r.violations, r.points_off_plane, r.normals_off, r.axes_off,
                r.outside, r.wrong_mu, r.part_force_outside, r.part_force_backward, r.sum_off,
                r.points_on[0], r.points_on[1]);
    return r;
}

void check_admissible(const WallRun& r) {
    CHECK(r.violations == 0);
    CHECK(r.points_off_plane == 0);
    CHECK(r.normals_off == 0);
    CHECK(r.axes_off == 0);
    CHECK(r.outside == 0);
    CHECK(r.wrong_mu == 0);
    CHECK(r.part_force_outside == 0);
    CHECK(r.part_force_backward == 0);
    CHECK(r.sum_off == 0);
}

PushConfig push_along(const Eigen::Vector3d& d, double magnitude) {
    PushConfig p;
    p.start = 0.5;
    p.duration = 0.2;
    p.magnitude = magnitude;
    p.direction = {d.x(), d.y(), d.z()};
    p.point = PushPoint::BothShoulders;
    return p;
}

// A wall at 30 deg (its normal toward the robot's front left), 0.3 m from O; the robot pushed
// 150 N x 0.2 s along n_h (sim_push's strong push, which takes the trunk to the square wall)
// meets it: the trunk touches that wall, where the plane is, and every contact is admissible.
void yawed_wall_met_along_its_normal() {
    ScenarioConfig c;
    c.wall.yaw = 30 * kDeg;
    const Eigen::Vector3d nh = horizontal_normal(c.wall);
    c.pushes.push_back(push_along(nh, 150));
    const WallRun r = run(c, 2.0, 0);
    check_admissible(r);
    CHECK(r.fall.fallen);
    CHECK(r.fall.reason == "trunk touches the wall");
    CHECK(r.first_time > 0.5);
    // The first point on the wall is on the robot's front, straight ahead along n_h: within
    // the trunk's half width (0.1 m) of the line through O along n_h.
    const Simulator probe(c);
    const Eigen::Vector3d rel = r.first_point - probe.shoulder_axis_point();
    const Eigen::Vector3d th(-nh.y(), nh.x(), 0);
    CHECK_LE(std::fabs(rel.dot(th)), 0.1);
    CHECK_NEAR(rel.dot(nh), 0.3, 0.01);  // on the plane (incline 0): 0.3 m along n_h
    // robot_state_t's trunk_wall_force at the fall: against n_h, its normal part the largest
    // (inside the pyramid of mu 0.8: |f.t1|, |f.t2| <= 0.8 f.n).
    const double fn = -r.last_trunk.dot(nh);
    std::printf("  trunk wall force at the fall (%.2f, %.2f, %.2f) N, %.2f N against n_h\n",
                r.last_trunk.x(), r.last_trunk.y(), r.last_trunk.z(), fn);
    CHECK(fn > 1.0);
    CHECK_LE((r.last_trunk + fn * nh).norm(), std::sqrt(2.0) * 0.8 * fn * 1.001);
}

// A side wall (yaw 90: at the robot's left) 0.25 m from O, and a push toward +y (the left):
// the robot's left side meets it on the plane y = O_y + 0.25, the wall pushing it back (-y).
void side_wall_met_by_lateral_push() {
    ScenarioConfig c;
    c.wall.enabled = false;
    WallConfig side;
    side.distance = 0.25;
    side.yaw = 90 * kDeg;
    c.extra_walls = {side};
    c.pushes.push_back(push_along(Eigen::Vector3d::UnitY(), 100));
    const WallRun r = run(c, 2.0, 1);
    check_admissible(r);
    CHECK(r.first_time > 0.5);
    CHECK(r.first_points > 0);
    const Simulator probe(c);
    const Eigen::Vector3d o = probe.shoulder_axis_point();
    // The plane y - O_y = 0.25 (cos 90 deg is 6e-17: x contributes nothing), the point inside
    // it by its depth, at most a few mm.
    CHECK_NEAR(r.first_point.y() - o.y(), 0.25, 0.005);
    CHECK(r.first_part == Part::LeftHand || r.first_part == Part::Arm ||
          r.first_part == Part::Trunk);
    CHECK(r.points_on[0] == 0);  // the primary is off: nothing on it
}

// Two walls at once, a corner (front at 0.3 m, left at 0.25 m), pushed toward it at 45 deg:
// every contact on either wall is on its own plane, inside its own pyramid (the side wall with
// another friction), and both walls are met (measured: the left arm on the side wall from
// 0.66 s, the trunk on the front wall at the fall, 0.88 s).
void corner_of_two_walls() {
    ScenarioConfig c;
    WallConfig side;
    side.distance = 0.25;
    side.yaw = 90 * kDeg;
    side.friction = 0.4;
    c.extra_walls = {side};
    c.pushes.push_back(push_along(Eigen::Vector3d(1, 1, 0).normalized(), 150));
    const WallRun r = run(c, 2.0, 0);
    check_admissible(r);
    CHECK(r.first_time > 0.5);
    CHECK(r.fall.fallen);
    CHECK(r.points_on[0] > 0 && r.points_on[1] > 0);  // both walls carried the robot
}

// Yaw 0 is the pre-yaw wall bit for bit: the plane of the old formula n = (-1, 0, mu) / s,
// offset n . (O + (rho, 0, 0)) (+0 in y, not -0), and the same wall given as an extra wall with
// the primary off gives the same trajectory to the last bit (the surfaces collide in the same
// order: floor, then the walls).
void yaw_zero_is_the_old_wall() {
    const Eigen::Vector3d o(0.0123, -0.0045, 0.801);
    for (double mu : {0.0, 0.2, -0.35}) {
        for (double d : {0.3, 0.45}) {
            WallConfig w;
            w.distance = d;
            w.incline = mu;
            const WallPlane pl = wall_plane(w, o);
            const double s = std::sqrt(1 + mu * mu);
            const Eigen::Vector3d n_old(-1 / s, 0, mu / s);
            CHECK(pl.normal.x() == n_old.x() && pl.normal.y() == n_old.y() &&
                  pl.normal.z() == n_old.z());
            CHECK(!std::signbit(pl.normal.y()));
            CHECK(pl.offset == n_old.dot(o + Eigen::Vector3d(d, 0, 0)));
        }
    }
    ScenarioConfig a;
    a.pushes.push_back(push_along(Eigen::Vector3d::UnitX(), 150));
    ScenarioConfig b = a;
    b.wall.enabled = false;
    b.extra_walls = {a.wall};
    Simulator sa(a), sb(b);
    PdStandIn pa(a.sea, 20.0, 1.0, a.step), pb(b.sea, 20.0, 1.0, b.step);
    int differ = 0, steps = 0;
    while (sa.time() < 1.5 && !sa.fall().fallen) {
        pa.step(sa);
        pb.step(sb);
        sa.step();
        sb.step();
        ++steps;
        const RobotTruth ta = sa.truth(), tb = sb.truth();
        const int trunk = static_cast<int>(Part::Trunk);
        if (ta.com != tb.com || ta.pelvis_pitch != tb.pelvis_pitch || ta.q != tb.q ||
            ta.contacts.wall[trunk] != tb.contacts.wall[trunk] ||
            ta.contacts.by_wall[0][trunk] != tb.contacts.by_wall[1][trunk])
            ++differ;
    }
    std::printf("  primary wall vs the same as extra_walls[0]: %d steps, %d differ; fall %s at "
                "%.3f / %s at %.3f s\n",
                steps, differ, sa.fall().reason.c_str(), sa.fall().time, sb.fall().reason.c_str(),
                sb.fall().time);
    CHECK(differ == 0);
    CHECK(sa.fall().fallen && sb.fall().fallen && sa.fall().time == sb.fall().time);
}

// The message of what Simulator(c) throws (std::invalid_argument), "" when it does not.
std::string refusal(const ScenarioConfig& c) {
    try {
        Simulator s(c);
    } catch (const std::invalid_argument& e) {
        std::printf("  refused: %s\n", e.what());
        return e.what();
    }
    return "";
}

bool has(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

// A wall through the initial stance, or out of range, is refused naming the wall (and the
// shape, or the field); the walls that clear the stance are accepted.
void bad_walls_refused() {
    ScenarioConfig c;
    c.wall.distance = 0.05;  // through the chest
    std::string e = refusal(c);
    CHECK(has(e, "wall cuts the robot's initial stance"));
    CHECK(!has(e, "extra_walls"));
    c = ScenarioConfig{};
    WallConfig side;
    side.distance = 0.1;  // through the left arm
    side.yaw = 90 * kDeg;
    c.extra_walls = {WallConfig{}, side};
    e = refusal(c);
    CHECK(has(e, "extra_walls[1] cuts the robot's initial stance: shape "));
    side.distance = 0.25;
    c.extra_walls = {side};
    CHECK(refusal(c).empty());
    c.extra_walls[0].friction = -0.1;
    CHECK(has(refusal(c), "extra_walls[0].friction: -0.10000000000000001 is out of range"));
    c.extra_walls[0].friction = 0.8;
    c.extra_walls[0].yaw = 4.0;
    CHECK(has(refusal(c), "extra_walls[0].yaw"));
    c.extra_walls[0].yaw = 0.5;
    c.extra_walls[0].distance = std::nan("");
    CHECK(has(refusal(c), "extra_walls[0].distance"));
    c.extra_walls[0].distance = 0.4;
    c.extra_walls[0].enabled = false;
    CHECK(has(refusal(c), "extra_walls[0].enabled"));
    c.extra_walls.assign(kMaxExtraWalls + 1, WallConfig{});
    CHECK(has(refusal(c), "extra_walls: 4 walls, at most 3"));
    c = ScenarioConfig{};
    c.wall.incline = 1.5;
    CHECK(has(refusal(c), "wall.incline"));
}

}  // namespace

int main() {
    RUN(yaw_zero_is_the_old_wall);
    RUN(bad_walls_refused);
    RUN(yawed_wall_met_along_its_normal);
    RUN(side_wall_met_by_lateral_push);
    RUN(corner_of_two_walls);
    return check::summary("sim_walls");
}
