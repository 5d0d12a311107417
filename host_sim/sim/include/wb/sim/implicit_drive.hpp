// implicit_drive.hpp - spring-dampers realised by ODE constraint rows (ERP/CFM), so that they
// are integrated implicitly and stay stable whatever the stiffness-to-inertia ratio.
//
// ODE solves each row as  J v' = c - CFM * lambda  (lambda a force, v' the velocity after the
// step, src/ode/step.cpp adds CFM/h to the diagonal). For a one-axis motor row, c = vel. With
//     CFM = 1 / (kp h + kd),   vel = (kp (q_t - q) + kd qd_t) / (kp h + kd)
// the row force is  lambda = kp (q_t - q - h qd') + kd (qd_t - qd')
//                          = kp (q_t - q') + kd (qd_t - qd'),   q' = q + h qd'
// i.e. a spring-damper evaluated at the END of the step (backward Euler): unconditionally
// stable. For a position row (contact, joint stop) the same algebra gives the classic
//     ERP = h kp / (h kp + kd),  CFM = 1 / (h kp + kd)
// (ODE manual, "How to use ERP and CFM"; reference/anchors/sim-hil-lcm.md 6.3).
#pragma once

namespace wb::sim {

struct ErpCfm {
    double erp, cfm;
};

inline ErpCfm erp_cfm(double kp, double kd, double h) {
    const double den = h * kp + kd;
    return {h * kp / den, 1.0 / den};
}

// Motor-row parameters of the implicit spring-damper kp (q_t - q') + kd (qd_t - qd') - b qd',
// where b is an extra viscous term to the parent (joint friction).
struct MotorRow {
    double vel, cfm;
};

inline MotorRow implicit_spring_row(double kp, double kd, double b, double q_target,
                                    double qd_target, double q, double h) {
    const double den = kp * h + kd + b;
    return {(kp * (q_target - q) + kd * qd_target) / den, 1.0 / den};
}

}  // namespace wb::sim
