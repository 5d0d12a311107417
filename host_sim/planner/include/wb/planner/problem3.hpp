// problem3.hpp - eq. 19 for the three-joint arm (arm3.hpp) and a wall plane: data and answer.
//
// Minimise ||C_C K_Cd - I|| (norm3.hpp) over q = [q1, r, q2] and k_qi in R^3 subject to
//   n . hand(q) = rho          the hand on the wall plane (eq. 13 in 3-D), n a unit vector
//   n . elbow(q) <= rho        the elbow not through the wall (eq. 16)
//   q_min <= q <= q_max        eq. 15
//   k_qi_min <= k_qi <= k_qi_max  eq. 18
// with C_C = J K_q^-1 J^T (eq. 9), k_qj = k_qf k_qi / (k_qf + k_qi) (eq. 17), K_C = C_C^-1.
//
// planar = true is the 2-D problem embedded (README "Eq. 19 in 3-D"): it needs n_y = 0 and the
// roll pinned (q_min[1] = q_max[1] = 0); the roll is then rigid (not a compliance of the arm)
// and the cost is the 2-D cost (norm.hpp) of the sagittal block of C_C and K_Cd, so the
// answer is the 2-D planner's.
#pragma once

#include <string>

#include "wb/planner/arm3.hpp"
#include "wb/planner/norm3.hpp"
#include "wb/planner/problem.hpp"

namespace wb::planner {

struct Problem3 {
    Arm3Model arm = coman_arm3(ArmSide::kRight);
    Vec3 normal = Vec3(1, 0, 0);  // unit wall normal n, shoulder frame (towards the wall)
    double rho = 0.30;            // wall plane n . p = rho [m]
    Mat3 k_cd = Mat3::Identity();  // desired Cartesian stiffness K_Cd [N/m]
    // Passive SEA stiffness of pitch, roll, elbow [Nm/rad]: 120 each (models/coman/README.md,
    // the COMAN simulators' arm SEAs; the paper's 120).
    Vec3 k_qf = Vec3(120, 120, 120);
    Vec3 k_qi_max = Vec3(120, 120, 120);  // eq. 18 [Nm/rad] (as Problem)
    Vec3 k_qi_min = Vec3(1, 1, 1);        // eq. 18, > 0 for the reason Problem gives
    NormKind norm = NormKind::kWeightedFrobenius;
    bool planar = false;
};

struct SolveOptions3 {
    Method method = Method::kDefault;  // kDefault or kReference (kPaper is 2-D only)
    int grid_pitch = 48, grid_roll = 24;  // default method: seed grid over (q1, r) (README)
    int polish_starts = 3;                // grid local minima polished by SLSQP (best first)
    int polish_evaluations = 80;          // SLSQP objective calls per polish (default method)
    int reference_grid_pitch = 400, reference_grid_roll = 200;
    int reference_polish_starts = 60;
};

struct Residuals3 {
    double wall = 0;   // n . hand - rho [m]
    double elbow = 0;  // n . elbow - rho [m] (<= 0 when satisfied)
    Vec3 q_lower = Vec3::Zero(), q_upper = Vec3::Zero();        // [rad]
    Vec3 k_qi_lower = Vec3::Zero(), k_qi_upper = Vec3::Zero();  // [Nm/rad]
};

struct Result3 {
    Status status = Status::kInvalidProblem;
    bool feasible = false;
    Method method = Method::kDefault;
    std::string message;
    Vec3 q = Vec3::Zero();       // [q1, r, q2] (arm3.hpp) [rad]
    Vec3 q_urdf = Vec3::Zero();  // [ShSag, ShLat, Elbj] [rad]
    Vec3 k_qi = Vec3::Zero();    // [Nm/rad]; planar: the roll's is k_qi_max (held, rigid)
    Vec3 k_q = Vec3::Zero();     // eq. 17 [Nm/rad]
    double cost = 0;
    Residuals3 residuals;
    Vec3 elbow = Vec3::Zero(), hand = Vec3::Zero();
    Mat3 c_c = Mat3::Zero();  // eq. 9 [m/N] (planar: the roll's column left out)
    Mat3 k_c = Mat3::Zero();  // C_C^-1 [N/m] (planar: the sagittal block's inverse, y row 0)
    int evaluations = 0;
    double solve_time_us = 0;
};

// Empty when valid, else a message starting with the field name (normal, rho, kcd, kqf,
// kqimax, kqimin, qlim, planar).
std::string validate_problem3(const Problem3& p);

// The 2-D problem a planar Problem3 is (n = (1, -mu)/sqrt(1 + mu^2) in XZ: rho_2d = rho
// sqrt(1 + mu^2)); lengths from planar_arm, limits, stiffness of pitch and elbow.
Problem planar_problem(const Problem3& p);

Result3 solve3(const Problem3& p, const SolveOptions3& o = {});

}  // namespace wb::planner
