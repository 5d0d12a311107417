/*
 * bench_step_host.c - the control-step workload on the host, for callgrind instruction counts.
 * Usage: bench_step_host steady|worst|empty-steady|empty-worst [steps]
 * tools/bench_core.py runs it under `valgrind --tool=callgrind` and subtracts the empty loop.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "step_scenario.h"

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s steady|worst|empty-steady|empty-worst [steps]\n", argv[0]);
        return 2;
    }
    int steps = argc > 2 ? atoi(argv[2]) : 20000;
    const char *c = argv[1];
    int empty = strncmp(c, "empty-", 6) == 0;
    const char *kind_name = empty ? c + 6 : c;
    scenario_kind kind;
    if (strcmp(kind_name, "steady") == 0) {
        kind = SCENARIO_STEADY;
    } else if (strcmp(kind_name, "worst") == 0) {
        kind = SCENARIO_WORST;
    } else {
        fprintf(stderr, "unknown case '%s'\n", c);
        return 2;
    }
    scenario sc;
    scenario_prepare(&sc);
    volatile ajc_real sink = scenario_run(&sc, empty ? scenario_empty_step : ajc_joint_step, kind,
                                          steps);
    (void)sink;
    return 0;
}
