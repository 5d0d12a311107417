/*
 * bench_step.c - instructions per control step on the target instruction set, under QEMU.
 *
 * QEMU does not model cycle timing, so the honest cost figure is the instruction count. Run with
 * `-icount shift=0`: virtual time then advances exactly 1 ns per executed instruction, and the
 * SysTick, clocked from the 25 MHz CPU clock of the mps2 boards, ticks once per 40 instructions.
 * The program calibrates that (a block of 2000 NOPs), subtracts the measuring loop's own cost
 * (the same loop calling an empty function), and averages over many steps.
 * Output lines: "BENCH <case> <instructions per step>" (tools/bench_core.py reads them).
 */
#include <stdint.h>
#include <stdio.h>

#include "step_scenario.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define STEPS 20000

static uint32_t ticks(void) { return SYST_CVR & 0xFFFFFFu; }
static uint32_t elapsed(uint32_t t0, uint32_t t1) { return (t0 - t1) & 0xFFFFFFu; } /* down */

static volatile ajc_real sink;

static uint32_t measure(step_fn fn, scenario_kind kind)
{
    scenario sc;
    scenario_prepare(&sc);
    uint32_t t0 = ticks();
    sink = scenario_run(&sc, fn, kind, STEPS);
    return elapsed(t0, ticks());
}

static uint32_t nops(void)
{
    uint32_t t0 = ticks();
    __asm volatile(".rept 2000\n\tnop\n\t.endr" ::: "memory");
    return elapsed(t0, ticks());
}

/* per-step instruction count x100 from ticks, in integers (no float in the fixed images) */
static void report(const char *name, uint32_t t, uint32_t base, uint32_t ipt_milli)
{
    uint64_t c = ((uint64_t)(t - base) * ipt_milli) / (STEPS * 10u);
    printf("BENCH %s %lu.%02lu\n", name, (unsigned long)(c / 100), (unsigned long)(c % 100));
}

int main(void)
{
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5u; /* enable, processor clock, no interrupt */
    uint32_t cal = nops();
    if (cal == 0) {
        printf("SysTick did not advance: run under qemu with -icount shift=0\n");
        return 1;
    }
    uint32_t ipt_milli = (2000u * 1000u + cal / 2) / cal; /* instructions per tick x1000 */
    printf("CAL %lu.%03lu instructions per tick\n", (unsigned long)(ipt_milli / 1000),
           (unsigned long)(ipt_milli % 1000));
    uint32_t base_steady = measure(scenario_empty_step, SCENARIO_STEADY);
    uint32_t base_worst = measure(scenario_empty_step, SCENARIO_WORST);
    report("steady", measure(ajc_joint_step, SCENARIO_STEADY), base_steady, ipt_milli);
    report("worst", measure(ajc_joint_step, SCENARIO_WORST), base_worst, ipt_milli);
    return 0;
}
