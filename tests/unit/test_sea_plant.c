/*
 * test_sea_plant.c - the control core closed around a small series-elastic plant.
 *
 * Plant (COMAN arm SEA, models/coman/README.md), integrated in double with semi-implicit Euler
 * at 10 us, the controller sampling it with zero-order hold at 1 kHz or 5 kHz:
 *   J_m th'' = tau_m - D_m th' - k_qf (th - q) - d_s (th' - q')
 *   I_l q''  = k_qf (th - q) + d_s (th' - q') + tau_ext
 * J_m = 0.1387 kg m^2 (reflected), D_m = 25.5 Nms/rad (drive), k_qf = 120 Nm/rad,
 * d_s = 0.198 Nms/rad. Link: shoulder pitch with the elbow straight, I_l = 0.015 (upper arm about
 * the shoulder axis) + 0.633 kg forearm at 0.29 m = 0.068 kg m^2; and the elbow alone,
 * I_l = 0.633 kg at 0.11 m = 0.0077 + 0.0026 = 0.010 kg m^2.
 *
 * Checks: static stiffness - under a constant external link torque the steady link deflection is
 * tau_ext / k_q within 3% for alpha in {0.2, 0.5, 1.0} (eq. 24: k_q = alpha k_qf / 2);
 * stability - the response settles (within 2% of its final value by 2 s; the slowest case,
 * alpha = 0.2, has k_q = 12 Nm/rad and d = 0.36 Nms/rad: zeta ~ 0.2 on the shoulder link) and shows no limit
 * cycle (peak-to-peak over the last 0.5 s below 0.2% of the deflection), at 1 kHz and 5 kHz.
 */
#include <stdint.h>

#include "ajc_joint.h"
#include "ajc_test_util.h"
#include "check.h"

typedef struct {
    double th, th_dot, q, q_dot;
} plant;

static int32_t to_counts(double rad, int32_t cpr) { return (int32_t)floor(rad / 6.283185307179586 * cpr + 0.5); }

typedef struct {
    double mean, pp, settle_time, max_torque;
} response;

static response run(double alpha, double rate_hz, double link_inertia, double tau_ext)
{
    const double Jm = 0.1387, Dm = 25.5, kf = 120.0, ds = 0.198, h = 1e-5, T = 4.0;
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_default_params(&p);
    (void)ajc_joint_init(&s, &p);
    ajc_joint_default_setpoint(&sp);
    sp.q_d = 0;
    sp.k_qi = AJC_R(120.0); /* k_qi0 = k_qf: eq. 24 in the paper's form */
    sp.alpha = d2r(alpha);
    sp.c = AJC_R(0.03);
    sp.tau_cap = AJC_R(50.0);
    uint32_t period_ns = (uint32_t)(1e9 / rate_hz + 0.5);
    int sub = (int)(1.0 / rate_hz / h + 0.5);
    int steps = (int)(T * rate_hz);
    plant x = {0, 0, 0, 0};
    static double hist_q[5000 * 4]; /* static: large for an MCU stack */
    double tau = 0;
    response r = {0, 0, 0, 0};
    for (int k = 0; k < steps; k++) {
        int32_t lc = to_counts(x.q, p.link_counts_per_rev);
        int32_t mc = to_counts(x.th, p.motor_counts_per_rev);
        tau = r2d(ajc_joint_step(&s, &p, &sp, mc, lc, period_ns, NULL));
        if (fabs(tau) > r.max_torque) {
            r.max_torque = fabs(tau);
        }
        for (int i = 0; i < sub; i++) {
            double ts = kf * (x.th - x.q) + ds * (x.th_dot - x.q_dot);
            x.th_dot += h * (tau - Dm * x.th_dot - ts) / Jm;
            x.q_dot += h * (ts + tau_ext) / link_inertia;
            x.th += h * x.th_dot;
            x.q += h * x.q_dot;
        }
        hist_q[k] = x.q;
    }
    int tail = (int)(0.5 * rate_hz);
    double lo = 1e9, hi = -1e9, sum = 0;
    for (int k = steps - tail; k < steps; k++) {
        sum += hist_q[k];
        lo = hist_q[k] < lo ? hist_q[k] : lo;
        hi = hist_q[k] > hi ? hist_q[k] : hi;
    }
    r.mean = sum / tail;
    r.pp = hi - lo;
    r.settle_time = 0;
    for (int k = steps - 1; k >= 0; k--) {
        if (fabs(hist_q[k] - r.mean) > 0.02 * fabs(r.mean)) {
            r.settle_time = (k + 1) / rate_hz;
            break;
        }
    }
    return r;
}

static void check_case(double alpha, double rate, double inertia)
{
    const double tau_ext = 5.0;
    double k_q = alpha * 120.0 / 2.0;
    double want = tau_ext / k_q;
    response r = run(alpha, rate, inertia, tau_ext);
    printf("  alpha %.1f %5.0f Hz I_l %.3f: deflection %.5f rad (tau/k_q %.5f, %+.2f%%), "
           "p-p %.2e rad, settled at %.3f s\n",
           alpha, rate, inertia, r.mean, want, 100.0 * (r.mean - want) / want, r.pp,
           r.settle_time);
    CHECK_NEAR(r.mean, want, 0.03 * want);
    CHECK(r.pp < 0.002 * want);
    CHECK(r.settle_time < 2.0);
}

static void test_static_stiffness_shoulder_1khz(void)
{
    check_case(0.2, 1000, 0.068);
    check_case(0.5, 1000, 0.068);
    check_case(1.0, 1000, 0.068);
}
static void test_static_stiffness_shoulder_5khz(void)
{
    check_case(0.2, 5000, 0.068);
    check_case(0.5, 5000, 0.068);
    check_case(1.0, 5000, 0.068);
}
static void test_static_stiffness_elbow_1khz(void)
{
    check_case(0.2, 1000, 0.010);
    check_case(0.5, 1000, 0.010);
    check_case(1.0, 1000, 0.010);
}
static void test_static_stiffness_elbow_5khz(void)
{
    check_case(0.2, 5000, 0.010);
    check_case(0.5, 5000, 0.010);
    check_case(1.0, 5000, 0.010);
}

int main(void)
{
    printf("SEA plant closed loop, backend %s\n", AJC_BACKEND_NAME);
    RUN(test_static_stiffness_shoulder_1khz);
    RUN(test_static_stiffness_shoulder_5khz);
    RUN(test_static_stiffness_elbow_1khz);
    RUN(test_static_stiffness_elbow_5khz);
    return check_summary("sea_plant");
}
