/*
 * step_scenario.h - the control-step workload measured by `make bench`, shared by the target
 * benchmark (firmware/ports/qemu/bench_step.c, QEMU instruction counts) and the host benchmark
 * (tests/bench/bench_step_host.c, callgrind instruction counts), so both count the same thing.
 */
#ifndef STEP_SCENARIO_H
#define STEP_SCENARIO_H

#include "ajc_joint.h"

typedef ajc_real (*step_fn)(ajc_joint_state *, const ajc_joint_params *,
                            const ajc_joint_setpoint *, int32_t, int32_t, uint32_t,
                            ajc_joint_out *);

typedef enum {
    SCENARIO_STEADY = 0, /* setpoint fixed, stiffness settled: the common period */
    SCENARIO_WORST = 1   /* alpha changes every period: eq. 24 product and the k_q ramp */
} scenario_kind;

/* The joint's state before the measured loop (stiffness ramped up, moving sensors). */
typedef struct {
    ajc_joint_params p;
    ajc_joint_state s;
    ajc_joint_setpoint sp;
    ajc_joint_out o;
} scenario;

void scenario_prepare(scenario *sc);
/* Runs `steps` periods at 5 kHz with fn; returns a value the caller must consume. */
ajc_real scenario_run(scenario *sc, step_fn fn, scenario_kind kind, int steps);
/* A step function that does nothing, for the loop's own cost. */
ajc_real scenario_empty_step(ajc_joint_state *s, const ajc_joint_params *p,
                             const ajc_joint_setpoint *sp, int32_t m, int32_t l, uint32_t period,
                             ajc_joint_out *o);

#endif
