// simulator.hpp - the simulated COMAN: the whole public API of wb_sim.
//
// The boards' view: set_motor_torque(node, tau) in, sense() (raw encoder counts) out, step()
// once per 1 ms board period. Node ids: 1 right shoulder pitch (RShSag), 2 right elbow (RElbj),
// 3 left shoulder pitch (LShSag), 4 left elbow (LElbj). Everything else (legs, waist, shoulder
// roll/yaw) is position-held by the simulation itself. truth() is the ground truth for LCM and
// analysis; it never goes to a board.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wb/sim/config.hpp"
#include "wb/sim/contact.hpp"
#include "wb/sim/fall.hpp"
#include "wb/sim/stabilizer.hpp"

namespace wb::sim {

constexpr int kNumNodes = 4;
const char* node_joint_name(int node);  // "RShSag", ... ; nullptr when out of range
std::string default_model_path();       // the packaged 2013 URDF (ScenarioConfig::model_path)

// What a joint board reads: raw counts, exactly its encoders' convention.
struct NodeSense {
    int32_t link_counts = 0;   // absolute link encoder, SeaConfig::link_counts_per_rev
    int32_t motor_counts = 0;  // motor encoder counted at the output, motor_counts_per_rev
};

struct SimState {
    uint64_t step = 0;   // steps taken
    double time = 0;     // [s] sim time = step * h
    std::array<NodeSense, kNumNodes> node;  // index node - 1
};

// A push starting or ending in the last step (for the push-event LCM channel).
struct PushEvent {
    double time;
    int index;        // into ScenarioConfig::pushes
    bool started;     // false = ended
};

struct RobotTruth {
    double time = 0;
    uint64_t step = 0;
    ImuReading imu;                          // pelvis (Waist) IMU
    Eigen::Isometry3d pelvis, trunk;         // Waist and DWYTorso link poses
    double pelvis_pitch = 0, pelvis_roll = 0;
    double torso_pitch = 0, torso_roll = 0;  // DWYTorso (chest) pitch and roll in the world
    Eigen::Vector3d com, com_velocity;
    std::vector<double> q, qd, tau;          // per model joint; tau = drive/spring torque
    std::vector<double> effort;              // per model joint: its drive's force bound (URDF
                                             // effort; 0 = unbounded or not driven)
    std::array<Eigen::Vector3d, 2> hand;     // r_wrist, l_wrist frame origins
    ContactForces contacts;
    // SEA motor side per node: angle and speed at the output, the board's command, the torque
    // the drive realized (inside drive_envelope at the step's start speed), DriveSaturation bits.
    std::array<double, kNumNodes> motor_angle{}, motor_velocity{}, motor_command{},
        motor_torque{}, drive_speed{};  // drive_speed: the speed the envelope was taken at
    std::array<unsigned, kNumNodes> drive_saturation{};
    // each joint board's state as its last ACTUATOR frame said (set_board_state); -1 none yet
    std::array<int, kNumNodes> board_state{-1, -1, -1, -1};
    FallStatus fall;
    // Stick-figure points (world): link origins = joint centres, in stick_point_names() order.
    std::vector<Eigen::Vector3d> points;
};

// Names of RobotTruth::points: per side (r_, l_) sole, ankle, knee, hip, shoulder, elbow,
// wrist, then waist (pelvis) and torso (chest).
const std::vector<std::string>& stick_point_names();

class Simulator {
public:
    explicit Simulator(const ScenarioConfig& config);
    ~Simulator();
    Simulator(const Simulator&) = delete;
    Simulator& operator=(const Simulator&) = delete;

    void set_motor_torque(int node, double tau);  // [Nm] at the joint; held until changed
    // What the board reported with that command (its state: BOOT .. FAULT), for the record:
    // the simulation does not act on it.
    void set_board_state(int node, int state);
    void step();
    SimState sense() const;
    RobotTruth truth() const;

    double time() const;
    uint64_t steps() const;
    const ScenarioConfig& config() const;
    const std::vector<std::string>& joint_names() const;
    const std::vector<PushEvent>& push_events() const;  // of the last step
    const FallStatus& fall() const;
    // Steps taken twice because a leg/waist drive reached its force bound
    // (SolverConfig::lazy_drive_bounds); a diagnostic.
    uint64_t bound_redos() const;
    // LCP solves so far: dWorldStep calls (Dantzig) or TreeStep solves (Tree), the friction and
    // drive-bound redos included; a diagnostic (sim-bench reports it per step).
    uint64_t lcp_solves() const;

    // Test hooks: lock a joint (node id) at its current angle; the hand-shoulder geometry.
    void block_node(int node);
    Eigen::Vector3d shoulder_axis_point() const;  // mid-shoulder pitch axis at the start, world
    // The contact model of the last step (its points, their rows and forces; the walls' planes).
    const ContactModel& contacts() const;

    struct Impl;

private:
    std::unique_ptr<Impl> p_;
};

}  // namespace wb::sim
