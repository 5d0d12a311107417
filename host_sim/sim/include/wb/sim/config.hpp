// config.hpp - the scenario of one simulated trial: a plain struct with defaults.
//
// One ScenarioConfig defines a run completely (architecture principle "a trial is one config
// file"); describe() expands it to text for the trial log. A TOML loader will fill the same
// struct later. Sources of the numbers are given next to each one; "design" marks a choice of
// ours that no source fixes.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace wb::sim {

// Where a push is applied (the paper pushes both shoulders, then one shoulder).
enum class PushPoint { BothShoulders, RightShoulder, LeftShoulder, Trunk };

// A force profile: constant force `magnitude * direction` (world frame, direction normalised
// at use) for `duration` seconds from `start`; `ramp` seconds of linear rise and fall (0 = a
// rectangular pulse) keep the pulse band-limited when wanted.
struct PushConfig {
    double start = 1.0;                              // [s] sim time
    double duration = 0.1;                           // [s]
    double magnitude = 20.0;                         // [N]
    std::array<double, 3> direction = {1, 0, 0};     // world; +x = toward the wall
    double ramp = 0.0;                               // [s]
    PushPoint point = PushPoint::BothShoulders;
};

// A wall: a plane. Its horizontal unit normal from the robot toward the wall is
// n_h = (cos yaw, sin yaw, 0) in the world (yaw about +z from +x; positive yaw turns the normal
// toward +y, the robot's left). O is the midpoint of the two shoulder pitch axes' origins at the
// initial posture. The wall is the set of points p with
//   n_h . (p - O) = rho + mu (p_z - O_z),   rho = distance, mu = incline,
// i.e. eq. 14's line x = mu z + rho in the vertical plane of O along n_h (for yaw 0 the
// sagittal frame of the shoulder pitch axis, the paper's wall). README "Walls".
struct WallConfig {
    bool enabled = true;
    double distance = 0.3;   // rho = L [m]: paper "L ~= 0.3 m"
    double incline = 0.0;    // mu [-]: 0 = vertical wall
    double friction = 0.8;   // Coulomb coefficient hand/trunk-wall (design)
    double yaw = 0.0;        // [rad] direction of n_h about +z from +x (design: 0 = the paper's)
};

// Further walls besides the primary `wall` (design: a wall in front and one at the side, a
// corner). Bounded because the contact storage is sized once at construction (ODE keeps
// pointers into it through the step): every shape touching every surface with all its points
// must fit, and 1 + 3 walls (a room's four sides around the robot) is what a trial can use.
constexpr int kMaxExtraWalls = 3;
// Contact model: every contact point is a spring-damper normal to the surface, realised
// implicitly by ODE through ERP/CFM (see contact.hpp). Per contact point.
struct ContactConfig {
    double stiffness = 1.0e5;     // [N/m] per point: 8 foot points carry 278 N with 0.35 mm sink
    double damping = 1.0e3;       // [Ns/m] per point: ~0.5 critical for the 28 kg body on 8 points
    double floor_friction = 0.8;  // (task brief)
    int max_points = 4;           // per geom pair: the 4 corners of a flat sole
};

// Series-elastic arm drive (models/coman/README.md, "Series-elastic actuator data": the public
// COMAN Robotran simulators; Kollmorgen RBE-01211 motor, CSD-17 100:1 harmonic drive). The board's
// torque command is a current reference: the current-controlled drive realizes it exactly while
// the supply voltage allows, i.e. inside the envelope (at the output, motor speed w)
//   -V_t - b_emf w <= tau <= V_t - b_emf w,   V_t = N K_t V_max / R,  b_emf = N^2 K_t^2 / R,
// and within the current limit |tau| <= N K_t I_max and the gear's torque rating. Back-EMF is
// therefore no damper here (the current loop cancels it); it only shapes the envelope. The
// winding's electrical time constant L/R = 0.48 ms (0.32 mH / 0.664 ohm) is below the 1 ms step
// and is not modelled.
struct SeaConfig {
    double motor_inertia = 0.1387;     // [kg m^2] motor + gear, reflected to the output
    double friction = 0.19958;         // [Nms/rad] mechanical viscous friction at the output:
                                       // 1.9958e-5 Nms/rad at the motor x 100^2
    double gear_ratio = 100.0;         // N
    double torque_constant = 0.041;    // [Nm/A] K_t at the motor (= back-EMF constant, SI)
    double winding_resistance = 0.664; // [ohm] R
    double voltage_max = 40.0;         // [V] supply
    double current_max = 50.0;         // [A] drive current limit
    double gear_torque_limit = 50.0;   // [Nm] URDF effort, taken as the gear's rating (the URDF
                                       // marks its limits "fake"; no public source gives COMAN's)
    double spring_stiffness = 120.0;   // [Nm/rad] passive spring k_qf (paper K_qf = 120)
    double spring_damping = 0.198;     // [Nms/rad]
    int32_t link_counts_per_rev = 1 << 18;          // absolute link encoder (firmware default)
    int32_t motor_counts_per_rev = (1 << 14) * 100; // 14-bit motor encoder x 100:1
    int32_t link_offset = 0;          // counts at q = 0
    int32_t motor_offset = 0;         // counts at th_m = 0

    // Derived drive figures at the output.
    double voltage_torque() const {   // V_t [Nm]: torque at V_max and standstill (247 Nm)
        return gear_ratio * torque_constant * voltage_max / winding_resistance;
    }
    double bemf_damping() const {     // b_emf [Nms/rad] (25.3)
        return gear_ratio * gear_ratio * torque_constant * torque_constant / winding_resistance;
    }
    double current_torque() const {   // [Nm] torque at I_max (205 Nm)
        return gear_ratio * torque_constant * current_max;
    }
    double no_load_speed() const { return voltage_torque() / bemf_damping(); }  // [rad/s] (9.76)
};

// Position servos of the non-SEA joints (legs, waist, shoulder roll/yaw), as implicit PD.
struct ServoConfig {
    // Leg/waist: the COMAN leg joints are SEAs of 395.46 Nm/rad driven in position (README);
    // at the link the position-controlled drive looks like that spring in series with a stiff
    // servo, so the link stiffness is the spring's.
    double leg_stiffness = 395.46;    // [Nm/rad]
    double leg_damping = 20.0;        // [Nms/rad] design: the position loop's damping seen
                                      // through the spring; settles the ~1.4 Hz sway in ~0.5 s
    double arm_hold_stiffness = 200.0;  // [Nm/rad] shoulder roll/yaw hold (design)
    double arm_hold_damping = 2.0;      // [Nms/rad]
    double stop_stiffness = 2000.0;   // [Nm/rad] joint end stops (design: ~1 deg under 35 Nm)
    double stop_damping = 5.0;        // [Nms/rad]
    bool urdf_damping = true;         // add the URDF's joint damping (0.3 Nms/rad) as viscous
};

// Lower-body stabilizer (stabilizer.hpp, README "Lower-body stabilizer").
struct StabilizerConfig {
    bool enabled = true;
    double filter_hz = 8.0;           // IMU low-pass corner [Hz]
    // Ankle offset per rad (and rad/s) of shank lean / pelvis roll. kp = 0: the servo spring
    // already restores; a proportional term made the rebound after a 12 Ns push overshoot
    // past the heel (measured: Ka = 0.6 falls backward, Ka = 0 recovers).
    double ankle_kp = 0.0;            // [rad/rad]
    double ankle_kd = 0.3;            // [rad/(rad/s)]
    // Ankle and hip roll offset per rad (and rad/s) of pelvis roll (the lateral leg part). It
    // shared the sagittal ankle's 0 and 0.3 until the waist roll loop; reviewed under lateral
    // pushes (README "Lower-body stabilizer"), the 0.3 s rate term pumps the foot-to-foot
    // rocking (measured, 8 N s at the chest with the roll loop: pelvis roll peaks 0.035, 0.044,
    // 0.062 rad at 1, 2, 2.75 s; 0.6 s: falls; 0.1 s and 0: decays to 1e-4 rad by 3 s), so it
    // is 0 (design: the hip and ankle roll servo springs alone restore, as Ka = 0 in pitch).
    double lateral_kp = 0.0;          // [rad/rad]
    double lateral_kd = 0.0;          // [rad/(rad/s)]
    double hip_kp = 0.3;              // [rad/rad] hip offset: trunk upright
    double hip_kd = 0.06;             // [rad/(rad/s)] slows the trunk attitude change
    double max_offset = 0.12;         // [rad] bound of every leg offset (authority)
    bool height_hold = true;          // knee/hip IK keeping the hip height (horizontal CoM)
    // Upper body erect (paper Sec. II: the stabilizer "maintains the upper body erect"): the
    // waist pitch joint (URDF WaistLat) cancels the measured pelvis pitch, q_w* = -(Kw theta +
    // Dw theta'), so the torso's world pitch theta + q_w stays near zero whatever the legs do.
    double waist_kp = 1.0;            // [rad/rad] (design: full compensation)
    double waist_kd = 0.02;           // [rad/(rad/s)] (design: leads the 8 Hz filter's lag)
    double waist_max_offset = 0.30;   // [rad] inside WaistLat's -0.349 rad limit
    // The same in roll: the waist roll joint (URDF WaistSag, axis (0.94, 0, 0.34) in the pelvis
    // frame: its roll component is 0.94) cancels the measured pelvis roll, q_r* = -(Kr phi +
    // Dr phi') / 0.94, so the torso's world roll phi + 0.94 q_r stays near zero. Off: WaistSag
    // is a servo held at 0 relative to the pelvis (and may then be made rigid, rigid_joints).
    bool waist_roll_loop = true;
    double waist_roll_kp = 1.0;         // [rad/rad] (design: full compensation, as waist_kp)
    double waist_roll_kd = 0.02;        // [rad/(rad/s)] (design: as waist_kd, the filter's lag)
    double waist_roll_max_offset = 0.45;  // [rad] inside WaistSag's +-0.5236 rad limit (the
                                          // pitch bound's 86 % of its limit side)
};

// Initial posture [rad], URDF sign convention (README "Sign conventions").
struct PostureConfig {
    double hip_pitch = -0.45, knee = 0.9, ankle_pitch = -0.45;   // models/coman/README.md
    double shoulder_pitch = 0.0, shoulder_roll = 0.0, shoulder_yaw = 0.0;
    double elbow = -0.1;   // off the elbow's 0-rad end stop so the stop is not loaded at rest
};

// How ODE integrates (README "Step" and "Performance"). dWorldStep solves the constraint LCP
// exactly (Dantzig: O(rows^3)); Tree (the default) solves the same LCP through the robot's
// tree structure; dWorldQuickStep runs a pinned number of projected Gauss-Seidel
// (SOR) sweeps, O(rows x iterations), deterministic (the row shuffle is seeded per step). The
// default is an exact LCP: QuickStep was measured either inaccurate (SOR 1.0: 22 mrad of pitch
// error on a 46 mrad push response) or jittery (SOR 1.85: joint-speed noise up to 0.8 rad/s
// at rest) at the 25 sweeps that would make it ~13x real time (README, test sim_solver).
// Tree (TreeStep, tree_step.hpp): dWorldStep's rows and LCP for this robot, solved through the
// tree's sparsity; measured against dWorldStep the same trajectories to 1e-15 (test sim_tree),
// in about a fifth of the time (README "Performance"). The default since issue #20 (Dantzig
// before). Falls back to dWorldStep while a fixed joint exists (fixed_base,
// Simulator::block_node).
enum class Stepper { Dantzig, Quick, Tree };

struct SolverConfig {
    Stepper stepper = Stepper::Tree;
    int quick_iterations = 25;      // pinned PGS sweeps per step (Quick only)
    double quick_sor = 1.3;         // over-relaxation (ODE's default)
    // dWorldStep only: take each step with the force bounds of the leg/waist drives (URDF
    // effort, 50 Nm) off, and take it again with them only if a drive torque ended beyond its
    // bound. With CFM > 0 on every row the LCP has one solution, so a step whose unbounded
    // solution is within the bounds is that solution: the same physics (test sim_solver:
    // < 3e-15 rad on the push trials), and Dantzig no longer pivots on 11 of its 39 rows
    // outside the unbounded block (README "Performance": 9 % fewer instructions a step,
    // 1.13-1.20x the speed).
    bool lazy_drive_bounds = true;
    // Joints held rigid at the initial posture instead of as stiff servos: their bodies are
    // merged into one ODE body (6 constraint rows and 6 DOF fewer each). Only joints whose
    // setpoint never changes in a trial belong here (README "Rigid held joints"); an empty list
    // is the full 23-joint model.
    std::vector<std::string> rigid_joints = {"RShLat", "RShYaw", "LShLat", "LShYaw",
                                             "RHipYaw", "LHipYaw", "WaistYaw"};
};

struct ScenarioConfig {
    std::string model_path;        // empty = the packaged 2013 URDF (WB_SIM_DEFAULT_MODEL)
    double step = 0.001;           // [s] fixed ODE step (1 kHz, the board period)
    double duration = 5.0;         // [s] trial length (used by runners, not by Simulator)
    double gravity = 9.81;         // [m/s^2]
    uint64_t seed = 1;             // reserved: nothing in this milestone is random
    bool fixed_base = false;       // weld the pelvis to the world (tests, arm-only runs)
    double publish_rate = 500.0;   // [Hz] StatePublisher default
    WallConfig wall;                     // the primary wall (the one the planner plans for)
    std::vector<WallConfig> extra_walls; // at most kMaxExtraWalls, each enabled
    ContactConfig contact;
    SeaConfig sea;
    ServoConfig servo;
    StabilizerConfig stabilizer;
    PostureConfig posture;
    SolverConfig solver;
    std::vector<PushConfig> pushes;
};

// The fully expanded config as TOML-like `key = value` text (written into the trial log).
std::string describe(const ScenarioConfig& c);
const char* to_string(PushPoint p);
const char* to_string(Stepper s);

}  // namespace wb::sim
