// tree_step.hpp - the step of dWorldStep for this robot, solved with a sparse factorization.
//
// Why (README "Performance"): dWorldStep builds the dense matrix A = J M^-1 J^T + CFM/h of all
// 114 rows of the robot and solves its LCP with ODE's Dantzig method, which factors the
// unbounded block densely and then adds every bounded row (contacts) one by one with O(n^2)
// triangular solves: 99 % of the simulation's time, ~5 M instructions a step, and the friction
// redo pays all of it again. ODE's API offers no other exact solver (dWorldQuickStep is
// projected Gauss-Seidel: measured inaccurate or jittery here), and ODE's LCP is not part of
// its public API.
//
// TreeStep takes exactly dWorldStep's rows and formulas (ODE 0.16 step.cpp and the joints'
// getInfo2: hinge = ball rows + two alignment rows + a stop row at a limit, user AMotor drive
// row, contact normal and two friction rows; ERP, CFM, gravity, the implicit gyroscopic torque,
// the same velocity update and quaternion integration through ODE's own dDQfromW/dNormalize4)
// and solves the same LCP by structure instead of density:
//   * the unbounded rows E (hinge and unbounded drive rows) form a tree with the bodies: the
//     KKT matrix H = [M J_E^T; J_E -CFM/h] is factored block by block from the leaves to the
//     pelvis without fill-in (Baraff 1996, "Linear-time dynamics using Lagrange multipliers",
//     SIGGRAPH: the same elimination, with our CFM block instead of his zero);
//   * the bounded rows C (contacts, stop rows, bounded drives) are reduced onto themselves
//     through the Schur complement S = J_C G J_C^T + CFM_C/h, G the constrained inverse inertia
//     of the bodies they act on (6 solves with H per such body);
//   * the small box LCP S x = q + w (24 rows standing) is solved exactly by a primal active-set
//     method (solve_box_lcp: no Debian package has a box QP / LCP solver, and ODE's dSolveLCP is
//     internal). Every row has CFM > 0, so S is positive definite and the LCP with given bounds
//     has one solution: the same as Dantzig's, to round-off.
// Friction: ODE's Dantzig takes each friction row's bound from its normal force as it stands
// when the row is reached (the "friction index"); here the bound is taken from the normal
// forces of a first solve with the friction rows at zero, the same rule for every row at once.
// ContactModel's fixed point (absolute bounds mu f.n) then runs as before, but a redo re-solves
// only the small LCP: the factorization and S do not depend on the bounds.
//
// Only trees of hinges with their drives and contacts with the world: fixed joints (the test
// hooks fixed_base and block_node) are not supported; Simulator falls back to dWorldStep there.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <ode/ode.h>
#include <vector>

namespace wb::sim {

class OdeRobot;
class ContactModel;

// The box LCP S x = q + w with lo <= x <= hi: x_i = lo_i => w_i >= 0, x_i = hi_i => w_i <= 0,
// else w_i = 0 (ODE's convention), S symmetric positive definite: the KKT conditions of
// min 1/2 x'Sx - q'x over the box, solved by a primal active-set method from x (feasible after
// clamping) and state (per row: 0 free, -1 at lo, +1 at hi; kept as the warm start of the next
// call). Returns the number of iterations, or -1 if the iteration limit was reached.
int solve_box_lcp(const Eigen::MatrixXd& S, const Eigen::VectorXd& q, const Eigen::VectorXd& lo,
                  const Eigen::VectorXd& hi, Eigen::VectorXd& x, std::vector<int8_t>& state);

class TreeStep {
public:
    // The robot's live joints (hinge + drive AMotor) must form a tree over its ODE bodies;
    // throws std::invalid_argument otherwise.
    TreeStep(dWorldID world, OdeRobot& robot, ContactModel& contacts);
    ~TreeStep();
    TreeStep(const TreeStep&) = delete;
    TreeStep& operator=(const TreeStep&) = delete;

    // Rows of this step from the bodies, joints (drive parameters as set on the AMotors) and
    // this step's contacts; factors the unbounded rows and forms the LCP of the bounded ones.
    // Call again after changing a drive's force bound.
    void begin(double h);
    // Solves the LCP with the contacts' current friction bounds and writes the drives' and
    // contacts' dJointFeedback (as dWorldStep does); the bodies are not moved yet.
    void solve();
    // Takes the contacts' friction bounds again (after ContactModel::use_solved_normals); the
    // next solve() starts from the last solution.
    void update_friction_bounds();
    // Applies the solution of the last solve(): velocities, positions, accumulators cleared.
    void finish();

    int lcp_rows() const { return nc_; }       // bounded rows of the step
    uint64_t lcp_iterations() const { return lcp_iterations_; }  // active-set iterations, total
    uint64_t lcp_failures() const { return lcp_failures_; }      // iteration limit reached

    struct Impl;

private:
    Impl* p_;
    int nc_ = 0;
    uint64_t lcp_iterations_ = 0, lcp_failures_ = 0;
};

}  // namespace wb::sim
