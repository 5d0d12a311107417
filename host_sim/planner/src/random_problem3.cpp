// random_problem3.cpp - random 3-D problems (the distribution random_problem3.hpp states).
#include "wb/planner/random_problem3.hpp"

#include <cmath>

namespace wb::planner {

Problem3 random_problem3(std::mt19937_64& rng, ArmSide side) {
    std::uniform_real_distribution<double> u(0, 1);
    Problem3 p;
    p.arm = coman_arm3(side);
    const double yaw = -0.7 + 1.4 * u(rng), tilt = -0.35 + 0.7 * u(rng);
    p.normal = Vec3(std::cos(tilt) * std::cos(yaw), std::cos(tilt) * std::sin(yaw), std::sin(tilt));
    p.rho = 0.15 + 0.22 * u(rng);
    // A uniformly random rotation from a normalised Gaussian quaternion (drawn from rng, so the
    // set repeats; Eigen's UnitRandom uses std::rand).
    std::normal_distribution<double> g(0, 1);
    const Eigen::Quaterniond quat = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    const Mat3 rot = quat.toRotationMatrix();
    const Vec3 eig(500 + 15000 * u(rng), 500 + 15000 * u(rng), 500 + 15000 * u(rng));
    p.k_cd = rot * eig.asDiagonal() * rot.transpose();
    p.k_cd = 0.5 * (p.k_cd + p.k_cd.transpose());
    p.k_qi_max = Vec3(40 + 80 * u(rng), 40 + 80 * u(rng), 40 + 80 * u(rng));
    return p;
}

}  // namespace wb::planner
