// sea.cpp - SEA motor side and encoders.
#include "wb/sim/sea.hpp"

#include <algorithm>
#include <cmath>

namespace wb::sim {

int32_t angle_to_counts(double angle, int32_t counts_per_rev, int32_t offset) {
    return offset + static_cast<int32_t>(std::llround(angle * counts_per_rev / (2 * M_PI)));
}

double counts_to_angle(int32_t counts, int32_t counts_per_rev, int32_t offset) {
    return 2 * M_PI * (static_cast<double>(counts) - offset) / counts_per_rev;
}

SeaActuator::SeaActuator(const SeaConfig& c, double theta0) : c_(c), theta_(theta0) {}

void SeaActuator::command(double tau) {
    // A NaN command (a broken board) is treated as no torque, never propagated into ODE.
    tau_ = std::isfinite(tau) ? std::clamp(tau, -c_.torque_limit, c_.torque_limit) : 0.0;
}

MotorRow SeaActuator::advance(double q, double qd, double h, double link_damping) {
    const double k = c_.spring_stiffness, ds = c_.spring_damping, I = c_.motor_inertia;
    const double den = I + h * (c_.drive_damping + ds) + h * h * k;
    omega_ = (I * omega_ + h * (tau_ - k * (theta_ - q) + ds * qd)) / den;
    // Speed limit: an ideal governor at the output (the drive cannot turn faster).
    omega_ = std::clamp(omega_, -c_.speed_limit, c_.speed_limit);
    theta_ += h * omega_;
    return implicit_spring_row(k, ds, link_damping, theta_, omega_, q, h);
}

int32_t SeaActuator::motor_counts() const {
    return angle_to_counts(theta_, c_.motor_counts_per_rev, c_.motor_offset);
}

int32_t SeaActuator::link_counts(double q) const {
    return angle_to_counts(q, c_.link_counts_per_rev, c_.link_offset);
}

}  // namespace wb::sim
