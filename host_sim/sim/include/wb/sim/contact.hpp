// contact.hpp - environment (floor, wall), the robot's primitive collision shapes, and contact
// generation with force read-back.
//
// Contacts: each contact point is a soft constraint with ERP/CFM computed from the physical
// stiffness and damping of ContactConfig and the step (implicit_drive.hpp: erp_cfm), never
// hand-tuned. Friction is Coulomb with a pyramid: per point two tangent axes t1 (for a wall:
// up the wall, in the vertical plane of its normal; for the floor: world x) and t2 = n x t1,
// each friction
// component bounded by mu times the point's normal force, |f.t1| <= mu f.n, |f.t2| <= mu f.n
// (so a force on the pyramid's diagonal reaches sqrt(2) mu f.n: the inscribed cone is mu).
//
// Why the bounds are iterated (admissible_friction / use_solved_normals): dWorldStep's Dantzig
// LCP sets each friction row's bound from its normal force as it stands when the normal rows are
// solved with zero friction (ODE lcp.cpp, "findex"), and never updates it; the friction then
// changes the normal force. Where friction unloads a contact (a hand pressed to a wall, pulled
// down along it) the final friction can exceed mu times the final normal force: measured on the
// paper trial before this change, 671 of 1593 hand-contact samples were outside the pyramid, by
// up to 9.3x. The simulator therefore checks every point after each step and, where one is
// outside, takes the step again with absolute friction bounds mu f.n from the last solution
// (a fixed point: usually 1-3 redos), until every point lies inside the pyramid and the sliding
// ones within 2% of its face. Where it has not converged after 16 solves and a point is still
// outside (coupled points whose per-point secants oscillate, a bound jumped past the point's
// sticking kink: README "Friction"), the outside points' bounds are lowered to ones their normal
// forces carry until every point is inside (lower_to_admissible).
//
// Forces are read back through dJointFeedback structs in storage owned here, sized once, so the
// pointers ODE keeps stay valid through dWorldStep.
//
// Self-collision is off entirely: only robot-vs-environment pairs are tested. The stance
// posture and the sagittal pushes of the paper do not bring links into contact with each other;
// leaving it out removes a class of spurious contacts at the joints (documented in README).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <ode/ode.h>
#include <string>
#include <vector>

#include "wb/sim/config.hpp"

namespace wb::sim {

// Which part of the robot a shape belongs to, for force bookkeeping and the fall criterion.
enum class Part { RightFoot, LeftFoot, RightHand, LeftHand, Trunk, Arm };
constexpr int kNumParts = 6;
enum class Surface { Floor, Wall };
// The walls a ContactModel holds: the primary (index 0) and ScenarioConfig::extra_walls.
constexpr int kMaxWalls = 1 + kMaxExtraWalls;

struct Shape {
    std::string name;
    Part part;
    dGeomID geom;
};

// Net contact force on each part from each surface, world frame, on the robot [N], and the
// friction bookkeeping of the step. `wall` is the sum over every wall; `by_wall[k]` that of
// wall k alone (0 the primary, 1.. ScenarioConfig::extra_walls).
struct ContactForces {
    std::array<Eigen::Vector3d, kNumParts> floor, wall;
    std::array<int, kNumParts> floor_points{}, wall_points{};
    std::array<std::array<Eigen::Vector3d, kNumParts>, kMaxWalls> by_wall;
    std::array<std::array<int, kNumParts>, kMaxWalls> by_wall_points{};
    int friction_violations = 0;   // points outside their friction pyramid after the solve
    int friction_redos = 0;        // extra solves the friction fixed point took this step
    int friction_lowered = 0;      // of these, solves with lowered bounds after the cap
                                   // (ContactModel::lower_to_admissible)
    double max_friction_ratio = 0; // max over points of max(|f.t1|, |f.t2|) / (mu f.n)
    ContactForces() {
        floor.fill(Eigen::Vector3d::Zero());
        wall.fill(Eigen::Vector3d::Zero());
        for (auto& w : by_wall) w.fill(Eigen::Vector3d::Zero());
    }
};

// A wall's plane in world coordinates (config.hpp WallConfig; README "Walls"): the points p with
// n_h . (p - O) = rho + mu (p_z - O_z), n_h = (cos yaw, sin yaw, 0), O = `origin` (the midpoint
// of the shoulder pitch axes at the initial posture). Unit normal pointing back toward the
// robot (ODE keeps bodies on the normal's side): n = (-n_h + mu z) / sqrt(1 + mu^2). For yaw 0
// it is eq. 14's line x = mu z + rho of the shoulder's sagittal frame, n = (-1, 0, mu) / s.
struct WallPlane {
    Eigen::Vector3d normal;  // unit, toward the robot
    double offset;           // n . p = offset on the plane
};
WallPlane wall_plane(const WallConfig& w, const Eigen::Vector3d& origin);
// The walls of a scenario in ContactModel's order: the primary, then extra_walls.
std::vector<WallConfig> scenario_walls(const ScenarioConfig& c);
// "wall" for index 0, "extra_walls[k-1]" for the others (error messages, LCM).
std::string wall_name(size_t index);
// Throws std::invalid_argument naming the wall and the field when a value is out of range
// (distance > 0, |incline| <= 1, friction in [0, 2], |yaw| <= pi, all finite) or when there
// are more than kMaxExtraWalls extra walls.
void check_walls(const ScenarioConfig& c);

// Solves of one step's friction fixed point before it stops (Simulator: world_step, tree_step);
// a point it leaves outside its pyramid is then handled by ContactModel::lower_to_admissible.
constexpr int kMaxFrictionSolves = 16;

class ContactModel {
public:
    // walls[k] is wall k (scenario_walls: the primary first); a disabled one has no plane.
    ContactModel(dWorldID world, const ContactConfig& contact,
                 const std::vector<WallConfig>& walls, const Eigen::Vector3d& origin,
                 double step);
    ~ContactModel();
    ContactModel(const ContactModel&) = delete;
    ContactModel& operator=(const ContactModel&) = delete;

    // Shapes: box (sx, sy, sz) / capsule (radius, cylinder length along the link z) / sphere,
    // centred at `pos` in a link frame, axes along the link axes; `link_in_body` is that link's
    // frame in the ODE body's frame (OdeRobot::link_in_body: translate(-com) for an unmerged
    // link, whose ODE body origin is its COM).
    void add_box(const std::string& name, Part part, dBodyID body, const Eigen::Isometry3d& link_in_body,
                 const Eigen::Vector3d& pos, const Eigen::Vector3d& size);
    void add_capsule(const std::string& name, Part part, dBodyID body,
                     const Eigen::Isometry3d& link_in_body, const Eigen::Vector3d& pos, double radius,
                     double length);
    void add_sphere(const std::string& name, Part part, dBodyID body,
                    const Eigen::Isometry3d& link_in_body, const Eigen::Vector3d& pos, double radius);

    // Throws std::invalid_argument naming the wall and the shape when a shape is inside a wall
    // (the robot's initial stance cut by it: a config error, Simulator's constructor asks).
    void check_clear_of_walls() const;

    void collide();                 // before dWorldStep: creates this step's contact joints
    // After a solve: is every point inside its friction pyramid (within round-off), and is every
    // sliding point (friction at its bound) within 2% of the pyramid's face? Returns false when
    // the step must be solved again with use_solved_normals().
    bool friction_converged() const;
    // Re-creates this step's contact joints with absolute friction bounds mu f.n, f.n the normal
    // force of the last solve (the fixed point of the friction bounds; see the header).
    void use_solved_normals();
    // Is every point inside its friction pyramid (the first test of friction_converged)?
    bool friction_admissible() const;
    // When the fixed point stops at its cap (kMaxFrictionSolves) with a point outside its
    // pyramid: lowers the bound of each point outside to one the last solve's normal force
    // carries (the secant root of b = mu f.n(b) - m, within [0, min(b, mu f.n)]: never raised;
    // contact.cpp lower_bounds for why) and, from the kProjections-th lowering on, to 0; `solve`
    // re-solves the step with the new bounds (the contact joints or rows re-created). Repeats
    // until every point is inside: at most kProjections + points solves (an outside point has a
    // bound > 0, so each round past the projections zeroes one more), and none where the fixed
    // point ended inside, so every step it converged is unchanged. Returns the solves taken.
    static constexpr int kProjections = 4;
    template <class Solve>
    int lower_to_admissible(Solve&& solve) {
        int solves = 0;
        for (int round = 0; !friction_admissible(); ++round) {
            lower_bounds(round >= kProjections);
            solve();
            ++solves;
        }
        return solves;
    }
    ContactForces forces() const;   // after dWorldStep: from the feedback storage

    // For TreeStep (tree_step.hpp), which forms the contact rows itself: with ode_joints off,
    // collide() and use_solved_normals() create no ODE contact joints (the records, bounds and
    // feedback storage are kept as before; the step writes the feedback).
    void set_ode_joints(bool on) { ode_joints_ = on; }
    struct PointRow {
        dBodyID body;                  // the robot's body (ODE body 1; body 2 is the world)
        Eigen::Vector3d pos, n, t1, t2;  // contact point, normal into the robot, pyramid axes
        double depth;                  // penetration [m]
        double mu;                     // Coulomb coefficient
        double bound;                  // absolute friction bound, < 0: mu x normal force
        double erp, cfm;               // the soft normal row's (ContactConfig, implicit_drive)
    };
    size_t num_points() const { return used_; }
    PointRow point_row(size_t i) const;
    dJointFeedback& point_feedback(size_t i) { return feedback_[i]; }
    const dJointFeedback& point_feedback(size_t i) const { return feedback_[i]; }
    Part point_part(size_t i) const { return records_[i].part; }
    // The wall point i is on (index as in the constructor), -1 for the floor.
    int point_wall(size_t i) const { return env_[static_cast<size_t>(records_[i].env)].wall; }
    const std::vector<Shape>& shapes() const { return shapes_; }
    // Wall k's plane (index as in the constructor; a disabled wall's plane is computed too).
    const WallPlane& wall(size_t k = 0) const { return walls_.at(k).plane; }
    size_t num_walls() const { return walls_.size(); }

private:
    void add(const std::string& name, Part part, dGeomID g, dBodyID body,
             const Eigen::Isometry3d& link_in_body, const Eigen::Vector3d& pos);

    struct Record {
        Part part;
        Surface surface;
        int env;            // index into env_ (0 the floor, 1 + k wall k)
        dBodyID body;
        dContactGeom geom;
        double mu;          // Coulomb coefficient of the surface
        Eigen::Vector3d n, t1, t2;  // unit normal (into the robot) and the pyramid's axes
        double bound = -1;  // absolute friction bound of the current joint, -1: mu x normal
        double prev_bound = -1, prev_g = 0;  // the fixed point's previous (b, mu f.n) pair
    };
    struct PointForce {
        double fn, f1, f2;
    };
    PointForce point_force(size_t i) const;
    bool outside(size_t i) const;
    void lower_bounds(bool zero_outside);
    void recreate_joints();
    void create_joint(size_t i);
    dWorldID world_;
    dJointGroupID group_;
    // The environment's surfaces in collision order: the floor, then each enabled wall.
    struct Env {
        dGeomID geom;
        Surface surface;
        int wall;                     // wall index, -1 for the floor
        dSurfaceParameters params;    // mu, the soft ERP/CFM
    };
    struct Wall {
        WallPlane plane;
        dGeomID geom = nullptr;       // nullptr: disabled
    };
    std::vector<Env> env_;
    std::vector<Wall> walls_;
    dGeomID floor_ = nullptr;
    int max_points_;
    std::vector<Shape> shapes_;
    std::vector<dJointFeedback> feedback_;  // capacity fixed at construction
    std::vector<Record> records_;
    std::vector<dContactGeom> scratch_;     // dCollide output, reused every step
    size_t used_ = 0;
    int redos_ = 0, lowered_ = 0;
    bool ode_joints_ = true;
};

}  // namespace wb::sim
