/*
 * test_core.c - unit tests of the arm-joint control core (firmware/core), for one backend.
 * Built for the host (fixed and float, under ASan/UBSan) and for the Cortex-M3/M4F under QEMU.
 */
#include <stdint.h>
#include <string.h>

#include "ajc_joint.h"
#include "ajc_stiffness.h"
#include "ajc_test_util.h"
#include "check.h"

/* Tolerance for a single arithmetic result: a few LSB of the backend, at least 1e-5 relative. */
static double tol_of(double x) { return 4.0 * AJC_LSB + 2e-6 * fabs(x); }

static void test_eq17_series_stiffness(void)
{
    /* 120 in series with 120 is 60 (the paper's experiment); 40 gives 30; 0 is limp. */
    CHECK_NEAR(r2d(ajc_series_stiffness(AJC_R(120), AJC_R(120))), 60.0, tol_of(60));
    CHECK_NEAR(r2d(ajc_series_stiffness(AJC_R(120), AJC_R(40))), 30.0, tol_of(30));
    CHECK_NEAR(r2d(ajc_series_stiffness(AJC_R(120), AJC_R(1000))), 120.0 * 1000 / 1120,
               tol_of(107));
    CHECK_NEAR(r2d(ajc_series_stiffness(AJC_R(120), 0)), 0.0, 0.0);
    CHECK_NEAR(r2d(ajc_series_stiffness(AJC_R(120), AJC_R(-5))), 0.0, 0.0);
}

static void test_eq24_alpha_scaling(void)
{
    const ajc_real kf = AJC_R(120), kmax = AJC_R(120), amin = AJC_R(0.1);
    /* Eq. 24 with k_qi0 = k_qf: k_qi = (a/2)/(1-a/2) k_qf, series stiffness a k_qf / 2. */
    const double alphas[] = {1.0, 0.5, 0.2, 0.1};
    for (unsigned i = 0; i < sizeof alphas / sizeof alphas[0]; i++) {
        double a = alphas[i];
        double want = (a / 2) / (1 - a / 2) * 120.0;
        ajc_real ki = ajc_alpha_active_stiffness(kf, kf, d2r(a), amin, kmax);
        CHECK_NEAR(r2d(ki), want, 1e-4 * want + 8 * AJC_LSB);
        CHECK_NEAR(r2d(ajc_series_stiffness(kf, ki)), a * 60.0, 1e-4 * a * 60 + 8 * AJC_LSB);
    }
    /* General form: k_qi0 = 80 -> k0 = 48; alpha = 0.5 -> series 24 -> k_qi = 24*120/96 = 30. */
    CHECK_NEAR(r2d(ajc_alpha_active_stiffness(kf, AJC_R(80), AJC_R(0.5), amin, kmax)), 30.0,
               1e-4 * 30);
    /* alpha = 1 returns the optimized stiffness itself. */
    CHECK_NEAR(r2d(ajc_alpha_active_stiffness(kf, AJC_R(75.96), AJC_ONE, amin, kmax)), 75.96,
               1e-4 * 76);
}

static void test_eq24_clamps(void)
{
    const ajc_real kf = AJC_R(120), kmax = AJC_R(120), amin = AJC_R(0.2);
    /* alpha above 1 acts as 1, below alpha_min as alpha_min, negative as alpha_min. */
    CHECK_NEAR(r2d(ajc_alpha_active_stiffness(kf, kf, AJC_R(1.7), amin, kmax)), 120.0, tol_of(120));
    double at_min = (0.1 / 0.9) * 120.0;
    CHECK_NEAR(r2d(ajc_alpha_active_stiffness(kf, kf, AJC_R(0.01), amin, kmax)), at_min,
               1e-4 * at_min);
    CHECK_NEAR(r2d(ajc_alpha_active_stiffness(kf, kf, AJC_R(-3), amin, kmax)), at_min,
               1e-4 * at_min);
    /* An optimized k_qi0 above K_qimax is clamped to it before scaling. */
    CHECK_NEAR(r2d(ajc_alpha_active_stiffness(kf, AJC_R(500), AJC_ONE, amin, kmax)), 120.0,
               tol_of(120));
    /* The singular point of the inverse of eq. 17 (k_series = k_qf) and beyond return K_qimax. */
    CHECK_NEAR(r2d(ajc_active_for_series(kf, kf, AJC_R(900))), 900.0, tol_of(900));
    CHECK_NEAR(r2d(ajc_active_for_series(kf, AJC_R(300), AJC_R(900))), 900.0, tol_of(900));
    CHECK_NEAR(r2d(ajc_active_for_series(kf, 0, AJC_R(900))), 0.0, 0.0);
    /* Never above K_qimax, never negative, for a sweep of alphas. */
    for (int i = -20; i <= 40; i++) {
        ajc_real ki = ajc_alpha_active_stiffness(kf, kf, d2r(i * 0.05), amin, kmax);
        CHECK(ki >= 0 && ki <= kmax);
    }
}

static void test_init_rejects_bad_params(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_default_params(&p);
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_OK);
    CHECK_EQ_INT(ajc_joint_init(NULL, &p), AJC_ERR_NULL);
    p.link_counts_per_rev = 100;
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_ENCODER);
    ajc_joint_default_params(&p);
    p.k_qf = 0;
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_STIFFNESS);
    ajc_joint_default_params(&p);
    p.alpha_min = AJC_R(1.5);
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_STIFFNESS);
    ajc_joint_default_params(&p);
    p.q_min = p.q_max;
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_LIMITS);
    ajc_joint_default_params(&p);
    p.tau_max = AJC_R(-1);
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_LIMITS);
    ajc_joint_default_params(&p);
    p.vel_cutoff_hz = 0;
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_FILTER);
    ajc_joint_default_params(&p);
    p.torque_damping = AJC_R(-1);
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_FILTER);
    ajc_joint_default_params(&p);
    p.drive_v_torque = 0;
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_DRIVE);
    ajc_joint_default_params(&p);
    p.drive_bemf = AJC_R(-0.5);
    CHECK_EQ_INT(ajc_joint_init(&s, &p), AJC_ERR_DRIVE);
}

/* A joint with the defaults, stiffness already ramped to the setpoint's target. */
static void ready_joint(ajc_joint_state *s, ajc_joint_params *p, ajc_joint_setpoint *sp)
{
    ajc_joint_default_params(p);
    (void)ajc_joint_init(s, p);
    ajc_joint_default_setpoint(sp);
    sp->k_qi = AJC_R(120);
    sp->tau_cap = AJC_R(50);
    for (int i = 0; i < 200; i++) {
        (void)ajc_joint_step(s, p, sp, 0, 0, 1000000u, NULL);
    }
}

static void test_encoder_conversion(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ajc_joint_default_params(&p);
    p.link_offset = 1000;
    p.motor_offset = -2000;
    (void)ajc_joint_init(&s, &p);
    ajc_joint_default_setpoint(&sp);
    /* a quarter link revolution past the offset; motor 0.1 output rev past its offset */
    (void)ajc_joint_step(&s, &p, &sp, -2000 + 163840, 1000 + (1 << 16), 1000000u, &o);
    CHECK_NEAR(r2d(o.q), 1.5707963267948966, tol_of(1.57));
    CHECK_NEAR(r2d(o.th_m), 0.6283185307179586, tol_of(0.63));
    CHECK_NEAR(r2d(o.tau_s), 120.0 * (0.6283185307179586 - 1.5707963267948966), 2e-3);
}

static void test_stiffness_rate_limit(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ajc_joint_default_params(&p);
    (void)ajc_joint_init(&s, &p);
    ajc_joint_default_setpoint(&sp);
    sp.k_qi = AJC_R(120);
    sp.tau_cap = AJC_R(50);
    /* 1200 Nm/rad/s at 1 kHz: 1.2 Nm/rad of series stiffness per step, 50 steps to 60. */
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK_NEAR(r2d(o.k_q), 1.2, 1e-3);
    CHECK(o.limits & AJC_LIM_STIFF_RATE);
    for (int i = 1; i < 49; i++) {
        (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    }
    CHECK_NEAR(r2d(o.k_q), 1.2 * 49, 0.05);
    CHECK(o.limits & AJC_LIM_STIFF_RATE);
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK_NEAR(r2d(o.k_q), 60.0, tol_of(60));
    CHECK_NEAR(r2d(ajc_joint_active_stiffness(&s, &p)), 120.0, tol_of(120));
    CHECK(!(o.limits & AJC_LIM_STIFF_RATE));
    /* An alpha step down is also ramped, not applied at once; once there, eq. 24 holds:
     * alpha = 0.5 -> k_q = 30, k_qi = (0.25 / 0.75) 120 = 40. */
    sp.alpha = AJC_R(0.5);
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK_NEAR(r2d(o.k_q), 60.0 - 1.2, 1e-3);
    for (int i = 0; i < 30; i++) {
        (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    }
    CHECK_NEAR(r2d(o.k_q), 30.0, tol_of(30));
    CHECK_NEAR(r2d(ajc_joint_active_stiffness(&s, &p)), 40.0, 1e-4 * 40 + 8 * AJC_LSB);
}

static void test_impedance_and_torque_loop(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ready_joint(&s, &p, &sp);
    /* q_d = 0.1, q = th_m = 0 at rest: tau_d = 60 * 0.1 = 6, tau_m = 6 + 5 (6 - 0) = 36. */
    sp.q_d = AJC_R(0.1);
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK_NEAR(r2d(o.tau_d), 6.0, 1e-3);
    CHECK_NEAR(r2d(o.tau_m), 36.0, 6e-3);
    /* With the spring already carrying 6 Nm the loop only holds it: tau_m = tau_d = 6.
     * th_m = 0.05 rad = 0.05/(2 pi) * 1638400 counts. */
    int32_t m = (int32_t)(0.05 / 6.283185307179586 * 1638400.0 + 0.5);
    double th = m * 6.283185307179586 / 1638400.0;
    /* held there long enough for the motor velocity estimate of the jump to decay (the 150 Hz
     * filter: 0.515 per step), so the torque-loop damping D_t (th_m' - q') adds nothing */
    for (int i = 0; i < 40; i++) {
        (void)ajc_joint_step(&s, &p, &sp, m, 0, 1000000u, &o);
    }
    CHECK_NEAR(r2d(o.tau_s), 120 * th, 2e-3);
    CHECK_NEAR(r2d(o.tau_m), 6.0 + 5.0 * (6.0 - 120 * th), 0.05);
}

static void test_damping_proportional_to_stiffness(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ready_joint(&s, &p, &sp);
    sp.c = AJC_R(0.05);
    /* link moving at a constant 1 count per step at 1 kHz: v = 2 pi / 2^18 * 1000 rad/s */
    int32_t link = 0;
    for (int i = 0; i < 400; i++) {
        link += 10;
        (void)ajc_joint_step(&s, &p, &sp, 0, link, 1000000u, &o);
    }
    double v = 10 * 6.283185307179586 / 262144.0 * 1000.0;
    CHECK_NEAR(r2d(o.q_dot), v, 1e-3 * v + 4 * AJC_LSB);
    CHECK_NEAR(r2d(o.d), 0.05 * 60.0, 1e-3);
    double q = link * 6.283185307179586 / 262144.0;
    CHECK_NEAR(r2d(o.tau_d), 60.0 * (0 - q) - 3.0 * v, 0.01);
}

/* Moves the motor by dm and the link by dl counts per 1 ms step for 100 steps (the velocity
 * filters settle in about 20). */
static void move_steady(ajc_joint_state *s, const ajc_joint_params *p, ajc_joint_setpoint *sp,
                        int32_t dm, int32_t dl, ajc_joint_out *o)
{
    int32_t motor = 0, link = 0;
    for (int i = 0; i < 100; i++) {
        motor += dm;
        link += dl;
        (void)ajc_joint_step(s, p, sp, motor, link, 1000000u, o);
    }
}

static void test_torque_loop_damping_acts_on_deflection_rate(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ready_joint(&s, &p, &sp);
    sp.k_qi = 0; /* k_q ramps to 0: tau_d = 0, only the spring-torque loop acts */
    for (int i = 0; i < 100; i++) {
        (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    }
    CHECK_NEAR(r2d(o.k_q), 0.0, 0.0);
    /* The motor turning against a still link at 0.1 rad/s (26 counts per ms): the loop damps the
     * spring's deflection rate, tau_m = -K_t tau_s - D_t * 0.1 rad/s. */
    const double counts_per_rad_m = 1638400.0 / 6.283185307179586;
    int32_t dm = 26;
    double w = dm / counts_per_rad_m * 1e3;
    move_steady(&s, &p, &sp, dm, 0, &o);
    CHECK_NEAR(r2d(o.th_dot), w, 1e-3 * w + 4 * AJC_LSB);
    CHECK(fabs(r2d(o.tau_s)) < 20.0); /* inside the 50 Nm torque limit with the terms below */
    CHECK_NEAR(r2d(o.tau_m), -5.0 * r2d(o.tau_s) - 14.0 * w, 0.02);
    /* Motor and link turning together (no deflection rate): the damping adds nothing, so it does
     * not resist the arm's motion. 0.5 rad/s on both encoders. */
    ready_joint(&s, &p, &sp);
    sp.k_qi = 0;
    for (int i = 0; i < 100; i++) {
        (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    }
    int32_t dl = 21; /* 21 link counts per ms = 0.5033 rad/s; the motor the same in its counts */
    double wl = dl * 6.283185307179586 / 262144.0 * 1e3;
    int32_t dm2 = (int32_t)(wl * 1e-3 * counts_per_rad_m + 0.5);
    move_steady(&s, &p, &sp, dm2, dl, &o);
    double dw = r2d(o.th_dot) - r2d(o.q_dot);
    CHECK(fabs(dw) < 2e-3);
    CHECK_NEAR(r2d(o.tau_m), -5.0 * r2d(o.tau_s) - 14.0 * dw, 0.03);
}

static void test_drive_voltage_envelope(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    /* A drive with a low voltage torque so the envelope binds below the 50 Nm torque limit:
     * V_t = 40 Nm, b_emf = 25 Nms/rad: at 1 rad/s the motor can give 15 Nm forward, -65 back. */
    ajc_joint_default_params(&p);
    p.drive_v_torque = AJC_R(40.0);
    p.drive_bemf = AJC_R(25.0);
    p.torque_damping = 0;
    (void)ajc_joint_init(&s, &p);
    ajc_joint_default_setpoint(&sp);
    sp.k_qi = AJC_R(120);
    sp.tau_cap = AJC_R(50);
    const double counts_per_rad_m = 1638400.0 / 6.283185307179586;
    const double counts_per_rad_l = 262144.0 / 6.283185307179586;
    /* motor and link together at 1 rad/s, q_d far ahead: the loop asks for +50 Nm or more */
    int32_t motor = 0, link = 0;
    double w = 0, q = 0;
    for (int i = 1; i <= 400; i++) {
        q = i * 1e-3;
        motor = (int32_t)(q * counts_per_rad_m + 0.5);
        link = (int32_t)(q * counts_per_rad_l + 0.5);
        sp.q_d = d2r(q + 1.0);
        (void)ajc_joint_step(&s, &p, &sp, motor, link, 1000000u, &o);
    }
    w = r2d(o.th_dot);
    CHECK_NEAR(w, 1.0, 5e-3);
    CHECK(o.limits & AJC_LIM_DRIVE);
    CHECK(!(o.limits & AJC_LIM_TORQUE));
    CHECK_NEAR(r2d(o.tau_m), 40.0 - 25.0 * w, 4 * AJC_LSB + 1e-4);
    /* Braking (q_d behind): up to -V_t - b w = -65 Nm, so the 50 Nm limit binds, not the drive. */
    sp.q_d = d2r(q - 1.0);
    (void)ajc_joint_step(&s, &p, &sp, motor + (int32_t)(1e-3 * counts_per_rad_m + 0.5),
                         link + (int32_t)(1e-3 * counts_per_rad_l + 0.5), 1000000u, &o);
    CHECK_NEAR(r2d(o.tau_m), -50.0, tol_of(50));
    CHECK(o.limits & AJC_LIM_TORQUE);
    CHECK(!(o.limits & AJC_LIM_DRIVE));
    /* Beyond the no-load speed (40/25 = 1.6 rad/s), e.g. 3 rad/s driven by the link: the drive
     * can only brake, so even a forward demand gives a braking command, -(75 - 40) = -35 Nm. */
    ajc_joint_default_params(&p);
    p.drive_v_torque = AJC_R(40.0);
    p.drive_bemf = AJC_R(25.0);
    p.torque_damping = 0;
    (void)ajc_joint_init(&s, &p);
    for (int i = 1; i <= 400; i++) {
        q = 3.0 * i * 1e-3;
        sp.q_d = d2r(q + 0.5);
        (void)ajc_joint_step(&s, &p, &sp, (int32_t)(q * counts_per_rad_m + 0.5),
                             (int32_t)(q * counts_per_rad_l + 0.5), 1000000u, &o);
    }
    CHECK_NEAR(r2d(o.th_dot), 3.0, 0.02);
    CHECK(o.limits & AJC_LIM_DRIVE);
    CHECK_NEAR(r2d(o.tau_m), 40.0 - 25.0 * r2d(o.th_dot), 4 * AJC_LSB + 1e-4);
    CHECK(r2d(o.tau_m) < 0);
    /* The COMAN defaults: no-load speed V_t / b_emf = 9.76 rad/s at the link. */
    ajc_joint_default_params(&p);
    CHECK_NEAR(r2d(p.drive_v_torque) / r2d(p.drive_bemf), 9.756, 0.01);
}

static void test_position_limits_block_outward_torque(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ready_joint(&s, &p, &sp);
    /* Setpoint far beyond the upper limit is clamped to it. */
    sp.q_d = AJC_R(3.0);
    int32_t link = (int32_t)(1.70 / 6.283185307179586 * 262144.0); /* q = 1.70 > q_max = 1.66 */
    /* spring pulls the link back hard (th_m well below q): the torque loop would push outward */
    int32_t motor = (int32_t)(1.50 / 6.283185307179586 * 1638400.0);
    (void)ajc_joint_step(&s, &p, &sp, motor, link, 1000000u, &o);
    (void)ajc_joint_step(&s, &p, &sp, motor, link, 1000000u, &o);
    CHECK(o.limits & AJC_LIM_Q_D);
    CHECK(o.limits & AJC_LIM_POS_UPPER);
    CHECK(r2d(o.tau_d) <= 0.0);
    CHECK(r2d(o.tau_m) <= 0.0);
    /* Same below the lower limit, mirrored. */
    sp.q_d = AJC_R(-5.0);
    link = (int32_t)(-3.45 / 6.283185307179586 * 262144.0);
    motor = (int32_t)(-3.25 / 6.283185307179586 * 1638400.0);
    for (int i = 0; i < 3; i++) {
        (void)ajc_joint_step(&s, &p, &sp, motor, link, 1000000u, &o);
    }
    CHECK(o.limits & AJC_LIM_POS_LOWER);
    CHECK(r2d(o.tau_d) >= 0.0);
    CHECK(r2d(o.tau_m) >= 0.0);
    /* Inward torque is still allowed beyond a limit: link at 1.70, q_d = 0, spring relaxed. */
    sp.q_d = 0;
    link = (int32_t)(1.70 / 6.283185307179586 * 262144.0);
    motor = (int32_t)(1.70 / 6.283185307179586 * 1638400.0);
    for (int i = 0; i < 3; i++) {
        (void)ajc_joint_step(&s, &p, &sp, motor, link, 1000000u, &o);
    }
    CHECK(r2d(o.tau_m) < -10.0);
}

static void test_torque_limit(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ready_joint(&s, &p, &sp);
    sp.q_d = AJC_R(1.5);
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK_NEAR(r2d(o.tau_m), 50.0, tol_of(50));
    CHECK(o.limits & AJC_LIM_TORQUE);
    /* The setpoint's cap applies when lower, never raises the board limit. */
    sp.tau_cap = AJC_R(5);
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK_NEAR(r2d(o.tau_m), 5.0, tol_of(5));
    sp.tau_cap = AJC_R(500);
    sp.q_d = AJC_R(-1.5);
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK_NEAR(r2d(o.tau_m), -50.0, tol_of(50));
    /* tau_cap 0 (the default setpoint) commands no torque at all. */
    sp.tau_cap = 0;
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK_NEAR(r2d(o.tau_m), 0.0, 0.0);
}

static void test_setpoint_bounds_reported(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ready_joint(&s, &p, &sp);
    sp.c = AJC_R(5.0); /* above c_max = 0.1 */
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK(o.limits & AJC_LIM_SETPOINT);
    CHECK_NEAR(r2d(o.d), 0.1 * 60.0, 1e-3);
    sp.c = 0;
    sp.k_qi = AJC_R(10000); /* above K_qimax: applied as K_qimax */
    for (int i = 0; i < 10; i++) {
        (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    }
    CHECK(o.limits & AJC_LIM_SETPOINT);
    CHECK_NEAR(r2d(o.k_q), 60.0, tol_of(60));
    CHECK_NEAR(r2d(ajc_joint_active_stiffness(&s, &p)), 120.0, tol_of(120));
}

static void test_period_change_recomputes_gains(void)
{
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ajc_joint_default_params(&p);
    (void)ajc_joint_init(&s, &p);
    ajc_joint_default_setpoint(&sp);
    /* same count rate seen at 5 kHz and then at 1 kHz gives the same velocity in rad/s */
    int32_t link = 0;
    for (int i = 0; i < 2000; i++) {
        link += 2;
        (void)ajc_joint_step(&s, &p, &sp, 0, link, 200000u, &o);
    }
    double v5 = 2 * 6.283185307179586 / 262144.0 * 5000.0;
    CHECK_NEAR(r2d(o.q_dot), v5, 2e-3 * v5);
    for (int i = 0; i < 400; i++) {
        link += 10;
        (void)ajc_joint_step(&s, &p, &sp, 0, link, 1000000u, &o);
    }
    CHECK_NEAR(r2d(o.q_dot), v5, 2e-3 * v5);
}

static void test_nan_setpoint_is_harmless(void)
{
#if defined(AJC_BACKEND_FLOAT)
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
    ready_joint(&s, &p, &sp);
    volatile float zero = 0.0f;
    float nan = zero / zero;
    sp.q_d = nan;
    sp.c = nan;
    sp.alpha = nan;
    sp.tau_cap = nan;
    (void)ajc_joint_step(&s, &p, &sp, 0, 0, 1000000u, &o);
    CHECK(o.tau_m == o.tau_m);
    CHECK_NEAR(r2d(o.tau_m), 0.0, 0.0); /* NaN cap -> no torque */
    CHECK(o.k_q >= 0 && o.k_q <= ajc_series_stiffness(p.k_qf, p.k_qi_max));
#endif
}

#if defined(AJC_BACKEND_FIXED)
/* ajc_add/ajc_sub/ajc_neg in 32-bit arithmetic give exactly ajc_sat64 of the 64-bit result:
 * on every pair of edge values (the range's ends, 0, +-1, +-LSB neighbours of the ends) and on
 * 200,000 pseudo-random pairs, half of them near the ends where the overflow path runs. */
static void test_fixed_add_sub_neg_saturate_exactly(void)
{
    static const int32_t edge[] = {INT32_MIN, INT32_MIN + 1, INT32_MIN + 2, -65536, -2, -1, 0,
                                   1, 2, 65536, INT32_MAX - 1, INT32_MAX, INT32_MAX / 2,
                                   INT32_MIN / 2, INT32_MAX / 2 + 1, INT32_MIN / 2 - 1};
    const unsigned n = sizeof edge / sizeof edge[0];
    unsigned bad = 0;
    for (unsigned i = 0; i < n; ++i) {
        bad += ajc_neg(edge[i]) != ajc_sat64(-(int64_t)edge[i]);
        for (unsigned j = 0; j < n; ++j) {
            bad += ajc_add(edge[i], edge[j]) != ajc_sat64((int64_t)edge[i] + edge[j]);
            bad += ajc_sub(edge[i], edge[j]) != ajc_sat64((int64_t)edge[i] - edge[j]);
        }
    }
    uint32_t x = 12345u;
    for (int k = 0; k < 200000; ++k) {
        x = x * 1664525u + 1013904223u; /* Numerical Recipes LCG: repeatable, no libc rand */
        uint32_t y = x * 1664525u + 1013904223u;
        x = y * 1664525u + 1013904223u;
        int32_t a = (int32_t)y, b = (int32_t)x;
        if (k & 1) { /* near the ends: the overflow path */
            a = (a < 0 ? INT32_MIN : INT32_MAX) - (a & 0xFFFF) * (a < 0 ? -1 : 1);
        }
        bad += ajc_add(a, b) != ajc_sat64((int64_t)a + b);
        bad += ajc_sub(a, b) != ajc_sat64((int64_t)a - b);
        bad += ajc_neg(a) != ajc_sat64(-(int64_t)a);
    }
    CHECK_EQ_INT(bad, 0);
}
#endif

int main(void)
{
    printf("control core, backend %s\n", AJC_BACKEND_NAME);
    RUN(test_eq17_series_stiffness);
    RUN(test_eq24_alpha_scaling);
    RUN(test_eq24_clamps);
    RUN(test_init_rejects_bad_params);
    RUN(test_encoder_conversion);
    RUN(test_stiffness_rate_limit);
    RUN(test_impedance_and_torque_loop);
    RUN(test_damping_proportional_to_stiffness);
    RUN(test_position_limits_block_outward_torque);
    RUN(test_torque_limit);
    RUN(test_torque_loop_damping_acts_on_deflection_rate);
    RUN(test_drive_voltage_envelope);
    RUN(test_setpoint_bounds_reported);
    RUN(test_period_change_recomputes_gains);
    RUN(test_nan_setpoint_is_harmless);
#if defined(AJC_BACKEND_FIXED)
    RUN(test_fixed_add_sub_neg_saturate_exactly);
#endif
    return check_summary("core");
}
