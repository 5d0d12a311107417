// test_planner_3d.cpp - eq. 19 in 3-D (problem3.hpp): the three-joint arm's kinematics against
// the URDF model of wb::sim, its Jacobian and inverse kinematics, the planar special case
// against the 2-D planner, free-roll problems against the reference, alpha in 3-D.
#include <cmath>
#include <cstdio>
#include <random>

#include "check.hpp"
#include "wb/planner/alpha.hpp"
#include "wb/planner/box_qp3.hpp"
#include "wb/planner/problem3.hpp"
#include "wb/planner/random_problem3.hpp"
#include "wb/planner/solver.hpp"
#include "wb/planner/stiffness.hpp"
#include "wb/sim/urdf_model.hpp"

using namespace wb::planner;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Hand and elbow of one arm from the URDF tree (wb::sim::RobotModel), in the shoulder frame of
// arm3.hpp: origin at the roll joint's frame (the ShLat child link), axes of the torso.
void urdf_points(const wb::sim::RobotModel& m, const char* side, const Vec3& a, Vec3* elbow,
                 Vec3* hand) {
    const std::string s(side);
    std::vector<double> q(m.joints().size(), 0.0);
    q[m.joint_index(s + "ShSag")] = a[0];
    q[m.joint_index(s + "ShLat")] = a[1];
    q[m.joint_index(s + "Elbj")] = a[2];
    const auto poses = m.forward_kinematics(q, Eigen::Isometry3d::Identity());
    const Eigen::Isometry3d torso = poses[m.body_index("DWYTorso")];
    const Eigen::Vector3d centre = poses[m.body_index(s + "Shr")].translation();
    const std::string wrist = s == "R" ? "r_wrist" : "l_wrist";
    const wb::sim::Frame& f = m.frame(wrist);
    const Eigen::Vector3d w = (poses[f.body] * f.pose).translation();
    *elbow = torso.linear().transpose() * (poses[m.body_index(s + "Elb")].translation() - centre);
    *hand = torso.linear().transpose() * (w - centre);
}

void kinematics_match_urdf_model() {
    const auto model = wb::sim::RobotModel::load(WB_SIM_TEST_MODEL);
    std::mt19937_64 rng(21);
    double worst = 0;
    for (ArmSide side : {ArmSide::kRight, ArmSide::kLeft}) {
        const Arm3Model arm = coman_arm3(side);
        std::uniform_real_distribution<double> u(0, 1);
        for (int k = 0; k < 200; ++k) {
            Vec3 q;
            for (int j = 0; j < 3; ++j) q[j] = arm.q_min[j] + u(rng) * (arm.q_max[j] - arm.q_min[j]);
            Vec3 elbow, hand;
            urdf_points(model, side == ArmSide::kRight ? "R" : "L", urdf_from_arm3(arm, q), &elbow,
                        &hand);
            const Arm3Pose pose = forward_kinematics3(arm, q);
            worst = std::max({worst, (pose.elbow - elbow).norm(), (pose.hand - hand).norm()});
        }
    }
    std::printf("  FK vs the URDF tree: worst %.2e m over 400 postures\n", worst);
    CHECK(worst < 1e-12);
}

void urdf_numbers_and_limits() {
    const Arm3Model right = coman_arm3(ArmSide::kRight), left = coman_arm3(ArmSide::kLeft);
    const UrdfMapping m = urdf_mapping(right);
    CHECK_NEAR(m.delta1, UrdfMapping{}.delta1, 1e-15);  // arm2r.hpp's kinks
    CHECK_NEAR(m.delta2, UrdfMapping{}.delta2, 1e-15);
    const ArmModel planar = planar_arm(right);
    CHECK_NEAR(planar.l1, std::hypot(0.015, 0.18), 1e-15);
    CHECK_NEAR(planar.l1, 0.1806, 1e-4);  // arm2r.hpp's rounded lengths
    CHECK_NEAR(planar.l2, 0.2205, 1e-4);
    CHECK_NEAR(right.q_min[1], -2.094, 0);
    CHECK_NEAR(right.q_max[1], 0.31415, 0);
    CHECK_NEAR(left.q_min[1], -right.q_max[1], 0);
    CHECK_NEAR(left.q_max[1], -right.q_min[1], 0);
    const ArmModel two = coman_arm();
    CHECK_NEAR(right.q_min[0], two.q_min[0], 1e-15);
    CHECK_NEAR(right.q_max[2], two.q_max[1], 1e-15);
    // Mirror: the left arm at roll -r is the right arm at roll r reflected in y.
    const Vec3 q(-0.7, -0.4, 1.3);
    const Arm3Pose a = forward_kinematics3(right, q);
    const Arm3Pose b = forward_kinematics3(left, Vec3(q[0], -q[1], q[2]));
    CHECK_NEAR(a.hand.x(), b.hand.x(), 1e-15);
    CHECK_NEAR(a.hand.y(), -b.hand.y(), 1e-15);
    CHECK_NEAR(a.hand.z(), b.hand.z(), 1e-15);
    // With the roll at 0 the arm is the 2-D arm in XZ (arm2r.hpp with the unrounded lengths).
    const ArmPose p2 = forward_kinematics(planar, Vec2(q[0], q[2]));
    const Arm3Pose p3 = forward_kinematics3(right, Vec3(q[0], 0, q[2]));
    CHECK_NEAR(p3.hand.x(), p2.hand.x(), 1e-15);
    CHECK_NEAR(p3.hand.z(), p2.hand.y(), 1e-15);
    CHECK_NEAR(p3.hand.y(), 0, 1e-15);
    CHECK_NEAR(p3.jacobian(0, 2), p2.jacobian(0, 1), 1e-15);
    CHECK_NEAR(p3.jacobian(2, 0), p2.jacobian(1, 0), 1e-15);
}

void jacobian_matches_finite_differences() {
    const Arm3Model arm = coman_arm3(ArmSide::kRight);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-2, 2);
    double worst = 0;
    for (int k = 0; k < 100; ++k) {
        const Vec3 q(u(rng), u(rng), u(rng));
        const Arm3Pose pose = forward_kinematics3(arm, q);
        for (int j = 0; j < 3; ++j) {
            Vec3 a = q, b = q;
            a[j] += 1e-6, b[j] -= 1e-6;
            const Vec3 fd = (forward_kinematics3(arm, a).hand - forward_kinematics3(arm, b).hand) / 2e-6;
            worst = std::max(worst, (fd - pose.jacobian.col(j)).norm());
        }
    }
    std::printf("  Jacobian vs central differences: worst %.2e m/rad\n", worst);
    CHECK(worst < 1e-8);
}

void inverse_kinematics_returns_every_branch() {
    const Arm3Model arm = coman_arm3(ArmSide::kRight);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-2.5, 2.5);
    int found = 0;
    for (int k = 0; k < 200; ++k) {
        const Vec3 q(u(rng), u(rng), u(rng));
        const Vec3 hand = forward_kinematics3(arm, q).hand;
        Vec3 sol[4];
        const int n = inverse_kinematics3(arm, hand, sol);
        CHECK(n >= 2 && n <= 4);  // two rolls per elbow sign that reaches the point's height
        bool has_original = false;
        for (int b = 0; b < n; ++b) {
            CHECK((forward_kinematics3(arm, sol[b]).hand - hand).norm() < 1e-12);
            const Vec3 d(std::remainder(sol[b][0] - q[0], 2 * kPi),
                         std::remainder(sol[b][1] - q[1], 2 * kPi), sol[b][2] - q[2]);
            if (d.norm() < 1e-9) has_original = true;
        }
        found += has_original;
    }
    CHECK(found == 200);
    Vec3 sol[4];
    CHECK(inverse_kinematics3(arm, Vec3(0.5, 0, 0), sol) == 0);   // beyond l1 + l2
    CHECK(inverse_kinematics3(arm, Vec3(0.01, 0, 0), sol) == 0);  // inside |l1 - l2|
}

// A 3-D problem that is the 2-D problem p2 (wall normal in XZ, roll pinned, planar).
Problem3 embed(const Problem& p2) {
    Problem3 p;
    p.arm.q_min[1] = p.arm.q_max[1] = 0;
    const double root = std::sqrt(1 + p2.mu * p2.mu);
    p.normal = Vec3(1, 0, -p2.mu) / root;
    p.rho = p2.rho / root;
    p.k_cd.setZero();
    p.k_cd(0, 0) = p2.k_cd(0, 0), p.k_cd(0, 2) = p2.k_cd(0, 1);
    p.k_cd(2, 0) = p2.k_cd(1, 0), p.k_cd(2, 2) = p2.k_cd(1, 1);
    p.k_cd(1, 1) = 5000;  // out of the planar cost
    p.k_qf = Vec3(p2.k_qf[0], 120, p2.k_qf[1]);
    p.k_qi_max = Vec3(p2.k_qi_max[0], 120, p2.k_qi_max[1]);
    p.k_qi_min = Vec3(p2.k_qi_min[0], 1, p2.k_qi_min[1]);
    p.planar = true;
    return p;
}

void planar_case_equals_2d_solver() {
    std::mt19937_64 rng(2013);
    std::uniform_real_distribution<double> u(0, 1);
    double worst_q = 0, worst_k = 0, worst_cost = 0;
    for (int k = 0; k < 30; ++k) {
        Problem p2;
        p2.arm = planar_arm(coman_arm3(ArmSide::kRight));
        if (k == 0) {  // Fig. 4a
            p2.rho = 0.30, p2.mu = 0;
            p2.k_cd = Vec2(2000, 10000).asDiagonal();
        } else {
            p2.rho = 0.15 + 0.22 * u(rng);
            p2.mu = -0.5 + u(rng);
            p2.k_cd = stiffness_from_ellipse(500 + 15000 * u(rng), 500 + 15000 * u(rng), kPi * u(rng));
            p2.k_qi_max = Vec2(40 + 80 * u(rng), 40 + 80 * u(rng));
        }
        p2.k_qf = Vec2(120, 120);
        const Result r2 = solve(p2);
        const Problem3 p3 = embed(p2);
        const Result3 r3 = solve3(p3);
        CHECK(r2.status == Status::kOk && r3.status == Status::kOk);
        const Problem back = planar_problem(p3);
        CHECK_NEAR(back.rho, p2.rho, 1e-15);
        CHECK_NEAR(back.mu, p2.mu, 1e-15);
        worst_q = std::max({worst_q, std::fabs(r3.q[0] - r2.q[0]), std::fabs(r3.q[2] - r2.q[1]),
                            std::fabs(r3.q[1])});
        worst_k = std::max({worst_k, std::fabs(r3.k_qi[0] - r2.k_qi[0]) / p2.k_qi_max[0],
                            std::fabs(r3.k_qi[2] - r2.k_qi[1]) / p2.k_qi_max[1]});
        worst_cost = std::max(worst_cost, std::fabs(r3.cost - r2.cost));
        if (std::fabs(r3.cost - r2.cost) > 1e-9) {
            std::printf("  problem %d: 3-D cost %.9f q [%.4f %.4f], 2-D cost %.9f q [%.4f %.4f]\n",
                        k, r3.cost, r3.q[0], r3.q[2], r2.cost, r2.q[0], r2.q[1]);
        }
        if (k == 0) {
            std::printf("  Fig. 4a 3-D planar: q = [%.6f, %.6f, %.6f] k_qi = [%.3f, %.3f] cost %.9f"
                        " (2-D: q = [%.6f, %.6f] cost %.9f)\n",
                        r3.q[0], r3.q[1], r3.q[2], r3.k_qi[0], r3.k_qi[2], r3.cost, r2.q[0],
                        r2.q[1], r2.cost);
            CHECK_NEAR(r3.q[0], -0.67, 0.1);
            CHECK_NEAR(r3.q[2], 1.44, 0.1);
            CHECK_NEAR(r3.k_qi[0], 120, 1e-9);
            CHECK_NEAR(r3.k_qi[2], 120, 1e-9);
        }
    }
    std::printf("  planar 3-D vs 2-D over 30 problems: |dq| %.2e rad, |dk_qi|/k_qimax %.2e, "
                "|dcost| %.2e\n", worst_q, worst_k, worst_cost);
    // Measured 1.4e-7 rad (1.9e-8 with a 24-point grid): the cost agrees to 1e-13, and at that
    // flatness both solvers stop anywhere within ~1e-7 rad of each other.
    CHECK(worst_q < 1e-6);
    CHECK(worst_k < 1e-8);
    CHECK(worst_cost < 1e-11);
}

void free_roll_default_equals_reference() {
    std::mt19937_64 rng(7);
    int optimal = 0, n = 0;
    for (int k = 0; k < 10; ++k) {
        const Problem3 p = random_problem3(rng, k % 2 ? ArmSide::kLeft : ArmSide::kRight);
        const Result3 d = solve3(p);
        SolveOptions3 o;
        o.method = Method::kReference;
        o.reference_grid_pitch = 120, o.reference_grid_roll = 60;  // planner-bench3: 400 x 200
        const Result3 ref = solve3(p, o);
        CHECK(d.status == ref.status);
        if (ref.status != Status::kOk) continue;
        ++n;
        CHECK(d.feasible && ref.feasible);
        CHECK(d.cost >= ref.cost * (1 - 1e-6) - 1e-7);  // no method beats the reference
        if (d.cost <= ref.cost * (1 + 1e-6) + 1e-7) {
            ++optimal;
        } else {
            std::printf("  not optimal: cost %.9f reference %.9f (q %.4f %.4f %.4f vs %.4f %.4f %.4f)\n",
                        d.cost, ref.cost, d.q[0], d.q[1], d.q[2], ref.q[0], ref.q[1], ref.q[2]);
        }
    }
    std::printf("  default optimal on %d/%d free-roll problems\n", optimal, n);
    CHECK(n >= 7);
    CHECK(optimal >= n - 1);
}

void box_qp3_against_brute_force() {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1, 1);
    double worst = 0;
    for (int k = 0; k < 40; ++k) {
        Eigen::Matrix3d a;
        for (int i = 0; i < 9; ++i) a(i / 3, i % 3) = u(rng);
        const Mat3 h = a * a.transpose() * (k % 5 == 0 ? 0.0 : 1.0) + (k % 7 == 0 ? Mat3::Zero() : Mat3(1e-3 * Mat3::Identity()));
        const Vec3 g(u(rng), u(rng), u(rng)), lo(-0.3, -0.2, 0.1), hi(0.4, 0.5, 0.6);
        const BoxQp3Solution s = solve_box_qp3(h, g, lo, hi);
        double brute = 1e300;
        const int m = 24;
        for (int i = 0; i <= m; ++i)
            for (int j = 0; j <= m; ++j)
                for (int l = 0; l <= m; ++l) {
                    const Vec3 x = lo + (hi - lo).cwiseProduct(Vec3(i, j, l) / m);
                    brute = std::min(brute, x.dot(h * x) - 2 * g.dot(x));
                }
        CHECK(s.f <= brute + 1e-12);
        CHECK((s.x.array() >= lo.array()).all() && (s.x.array() <= hi.array()).all());
        worst = std::max(worst, brute - s.f);
    }
    std::printf("  box QP3: worst brute - exact %.2e (>= 0: never above the grid)\n", worst);
}

void alpha3_is_the_projection_and_planar_equals_2d() {
    const Mat3 k_c = (Mat3() << 4859, 0, -1689, 0, 3000, 0, -1689, 0, 1081).finished();
    const Mat3 k_cd = Vec3(2000, 5000, 10000).asDiagonal();
    // Planar dp (y = 0) with K's y row/column decoupled: the 2-D alpha.
    Mat2 k2, kd2;
    k2 << 4859, -1689, -1689, 1081;
    kd2 << 2000, 0, 0, 10000;
    for (double ang : {0.0, 0.5, 1.2, 2.0, 3.0}) {
        const Vec3 dp(0.01 * std::cos(ang), 0, 0.01 * std::sin(ang));
        const AlphaResult a3 = alpha_scaling3(k_c, k_cd, dp);
        const AlphaResult a2 = alpha_scaling(k2, kd2, Vec2(dp.x(), dp.z()));
        CHECK_NEAR(a3.unclamped, a2.unclamped, 1e-15);
        CHECK(a3.status == a2.status);
    }
    // Eq. 22 literally: |f_Cd| / |f_C*| cos(theta), theta the angle between the forces.
    const Vec3 dp(0.004, -0.006, 0.003);
    const Vec3 fs = k_c * dp, fd = k_cd * dp;
    const double theta = std::acos(fs.dot(fd) / (fs.norm() * fd.norm()));
    const AlphaResult a = alpha_scaling3(k_c, k_cd, dp, {0.01, 1e-9});
    CHECK_NEAR(a.unclamped, fd.norm() / fs.norm() * std::cos(theta), 1e-12);
    // Eq. 21: alpha minimises |alpha f* - f_d| (a neighbour is worse).
    for (double e : {-1e-4, 1e-4}) {
        CHECK((a.unclamped * fs - fd).norm() < ((a.unclamped + e) * fs - fd).norm());
    }
    CHECK(alpha_scaling3(k_c, k_cd, Vec3::Zero()).status == AlphaStatus::kNoDisplacement);
    CHECK(alpha_scaling3(k_c, k_cd, Vec3(NAN, 0, 0)).status == AlphaStatus::kInvalidInput);
    CHECK_NEAR(alpha_scaling3(10 * k_c, k_c, dp, {0.2, 1e-9}).alpha, 0.2, 0);
}

void invalid_problems_name_the_field() {
    Problem3 p;
    p.normal = Vec3(1, 1, 0);
    CHECK(solve3(p).message.rfind("normal:", 0) == 0);
    p = Problem3();
    p.rho = -1;
    CHECK(solve3(p).message.rfind("rho:", 0) == 0);
    p = Problem3();
    p.k_cd(0, 1) = 5;
    CHECK(solve3(p).message.rfind("kcd:", 0) == 0);
    p = Problem3();
    p.k_qi_min[1] = 0;
    CHECK(solve3(p).message.rfind("kqimin:", 0) == 0);
    p = Problem3();
    p.planar = true;  // roll not pinned
    const Result3 r = solve3(p);
    CHECK(r.status == Status::kInvalidProblem && r.message.rfind("planar:", 0) == 0);
    p = Problem3();
    p.rho = 0.5;
    CHECK(solve3(p).status == Status::kWallUnreachable);
}

}  // namespace

int main() {
    RUN(kinematics_match_urdf_model);
    RUN(urdf_numbers_and_limits);
    RUN(jacobian_matches_finite_differences);
    RUN(inverse_kinematics_returns_every_branch);
    RUN(box_qp3_against_brute_force);
    RUN(planar_case_equals_2d_solver);
    RUN(free_roll_default_equals_reference);
    RUN(alpha3_is_the_projection_and_planar_equals_2d);
    RUN(invalid_problems_name_the_field);
    return check::summary("planner_3d");
}
