// impact.hpp - an impact-aware choice of the desired stiffness and of the damping while a hand
// is on the wall: the two choices the paper leaves open (Sec. V: "how to decide a desired
// translational Cartesian matrix, and ... how to vary the damping factor"), derived from the
// approach the robot measures when a hand lands. A documented option ([stiffness] mode =
// "impact"); the default is the paper's (K_Cd as configured, d = c k_q with one constant c).
//
// The model: the falling robot turns about the front edge of its soles (inertia I about that
// line, from its URDF), the shoulders moving toward the wall at v (the odometry), h_sh above the
// floor, so it turns at w = v / h_sh. The hands touch h_h above the floor; the trunk is d_sh from
// the wall at the shoulders' height, so a hand can give d_h = d_sh h_h / h_sh before the trunk
// touches. Seen at the hands, the robot is a mass m_h = I / h_h^2 arriving at v_h = w h_h. Arms
// of total normal stiffness K damped critically stop it within v_h / (e w_n), w_n = sqrt(K/m_h)
// (the peak of v t exp(-w_n t)); that is at most d_h when
//     K >= K_stop = m_h (v_h / (e d_h))^2 = I w^2 / (e d_h)^2.
// Each of the n hands on the wall then needs a normal stiffness K_stop / n: the desired K_Cd is
// raised along the wall's normal to at least that (K_Cd' = K_Cd + max(0, K_stop/n - n.K_Cd.n)
// n n^T; its stiffness along the wall stays the configured one), and alpha (eq. 22) matches the
// arm to K_Cd'. The damping constant makes the robot-on-arms mode critical for the stiffness the
// arms then have: with d = c k_q at every joint the hand's damping is c K_C, so the damping ratio
// is c w_n / 2 and c = 2 / w_n, with w_n = sqrt(n (n.K_Cd'.n) / m_h); bounded to
// [c_free, c_max] (c_max: the most the board takes, the DBC's 0.12 s; the loop analysis of
// firmware/core README keeps a loaded arm, >= 0.05 kg m^2, stable there).
#pragma once

#include "wb/planner/arm2r.hpp"

namespace wb::planner {

struct ImpactInput {
    double approach_speed = 0;  // v: the shoulders toward the wall [m/s] (<= 0: not approaching)
    double shoulder_height = 0; // h_sh above the floor [m]
    double hand_height = 0;     // h_h above the floor [m]
    double clearance = 0;       // d_sh: trunk to wall at the shoulders [m]
    double pivot_inertia = 0;   // I about the soles' front edge [kg m^2]
    int hands = 2;              // n: hands on (or landing on) the wall
    Vec2 normal = Vec2(-1, 0);  // the wall's unit normal toward the robot, shoulder frame (x, z)
};

struct ImpactParams {
    double c_free = 0.04;  // [s] the damping constant out of contact (the lower bound)
    double c_max = 0.12;   // [s] the board's largest (DBC SP_C range)
    double min_clearance = 0.01;  // [m] below it the trunk is at the wall: d_h taken as this
};

struct ImpactChoice {
    bool valid = false;   // false: the input does not define it (the paper's values stand)
    double k_stop = 0;    // K_stop [N/m], all hands together
    Mat2 k_cd = Mat2::Zero();  // K_Cd' [N/m]
    double damping_c = 0;      // [s]
    double hand_mass = 0;      // m_h [kg]
};

// K_Cd' and c for a landing (header); k_cd: the configured desired stiffness.
ImpactChoice impact_choice(const ImpactInput& in, const Mat2& k_cd, const ImpactParams& p = {});

}  // namespace wb::planner
