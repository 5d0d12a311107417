#include "step_scenario.h"

void scenario_prepare(scenario *sc)
{
    ajc_joint_default_params(&sc->p);
    (void)ajc_joint_init(&sc->s, &sc->p);
    ajc_joint_default_setpoint(&sc->sp);
    sc->sp.k_qi = AJC_R(120);
    sc->sp.c = AJC_R(0.03);
    sc->sp.tau_cap = AJC_R(50);
    sc->sp.q_d = AJC_R(0.3);
    for (int i = 0; i < 100; i++) { /* ramp the stiffness up first */
        (void)ajc_joint_step(&sc->s, &sc->p, &sc->sp, 0, 0, 200000u, &sc->o);
    }
}

__attribute__((noinline)) ajc_real scenario_empty_step(ajc_joint_state *s,
                                                       const ajc_joint_params *p,
                                                       const ajc_joint_setpoint *sp, int32_t m,
                                                       int32_t l, uint32_t period,
                                                       ajc_joint_out *o)
{
    (void)s;
    (void)p;
    (void)sp;
    (void)o;
    return (ajc_real)(m + l + (int32_t)period);
}

ajc_real scenario_run(scenario *sc, step_fn fn, scenario_kind kind, int steps)
{
    int32_t link = 0, motor = 0;
    ajc_real acc = 0;
    for (int i = 0; i < steps; i++) {
        link += (i & 7) - 3;
        motor += (i & 15) - 7;
        if (kind == SCENARIO_WORST) {
            sc->sp.alpha = (i & 1) ? AJC_R(0.5) : AJC_R(0.55);
        }
        acc = ajc_add(acc, fn(&sc->s, &sc->p, &sc->sp, motor, link, 200000u, &sc->o));
    }
    return acc;
}
