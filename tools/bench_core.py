#!/usr/bin/env python3
"""Instructions per control step of the arm-joint core, on the target ISA and on the host.

Target: the bench images built by `make firmware` (build/firmware/qemu/<combo>/bench_step.elf)
run under QEMU with -icount shift=0 (1 ns of virtual time per instruction; see bench_step.c).
Host: tests/bench/bench_step_host.c under valgrind --tool=callgrind, the empty-step loop
subtracted. Both count instructions, which are repeatable on a noisy machine; the table gives
each figure as a ratio to its goal and the fixed/float ratio on the same ISA.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

GOALS = {("m4f-float", "target"): 400, ("m3-fixed", "target"): 600}
TARGETS = [("m3-fixed", "mps2-an385"), ("m4f-float", "mps2-an386"), ("m4f-fixed", "mps2-an386")]


def run_qemu(elf, machine):
    cmd = ["qemu-system-arm", "-M", machine, "-icount", "shift=0", "-nographic",
           "-semihosting-config", "enable=on,target=native", "-kernel", elf]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if out.returncode != 0:
        sys.exit(f"bench: {elf} failed ({out.returncode}):\n{out.stdout}{out.stderr}")
    res = {}
    for line in out.stdout.splitlines():
        m = re.match(r"BENCH (\w+) ([0-9.]+)", line)
        if m:
            res[m.group(1)] = float(m.group(2))
    if set(res) != {"steady", "worst"}:
        sys.exit(f"bench: unexpected output from {elf}:\n{out.stdout}")
    return res


def callgrind_total(exe, case, steps):
    with tempfile.TemporaryDirectory() as tmp:
        outf = os.path.join(tmp, "cg.out")
        cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={outf}", exe, case,
               str(steps)]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            sys.exit(f"bench: callgrind {exe} {case} failed:\n{r.stderr}")
        with open(outf) as f:
            for line in f:
                if line.startswith("summary:") or line.startswith("totals:"):
                    return int(line.split()[1])
    sys.exit(f"bench: no total in callgrind output for {exe} {case}")


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fw-build", default="build/firmware", help="firmware build directory")
    ap.add_argument("--host-build", default="build/bench", help="non-sanitized host build")
    ap.add_argument("--steps", type=int, default=20000, help="steps per host measurement")
    ap.add_argument("--json", default="build/bench/core_bench.json", help="results file")
    args = ap.parse_args()

    rows = []
    for combo, machine in TARGETS:
        elf = os.path.join(args.fw_build, "qemu", combo, "bench_step.elf")
        if not os.path.exists(elf):
            sys.exit(f"bench: {elf} missing: run `make firmware` first")
        print(f"bench: QEMU {machine} {combo} ...", file=sys.stderr)
        r = run_qemu(elf, machine)
        rows.append({"where": "target", "combo": combo, **r})
    for backend in ("fixed", "float"):
        exe = os.path.join(args.host_build, "tests", f"bench_step_host_{backend}")
        if not os.path.exists(exe):
            sys.exit(f"bench: {exe} missing: build the bench configuration first")
        print(f"bench: callgrind host {backend} ...", file=sys.stderr)
        res = {}
        for case in ("steady", "worst"):
            full = callgrind_total(exe, case, args.steps)
            empty = callgrind_total(exe, "empty-" + case, args.steps)
            res[case] = (full - empty) / args.steps
        rows.append({"where": "host x86-64", "combo": f"host-{backend}", **res})

    print()
    print("instructions per control step (ajc_joint_step), steady = settled setpoint,")
    print("worst = alpha changing every period (eq. 24 product + stiffness ramp)")
    print(f"{'where':<12} {'cpu-backend':<12} {'steady':>8} {'worst':>8} {'goal':>6} "
          f"{'worst/goal':>10}")
    for r in rows:
        goal = GOALS.get((r["combo"], r["where"]))
        g = f"{goal}" if goal else "-"
        ratio = f"{r['worst'] / goal:.2f}" if goal else "-"
        print(f"{r['where']:<12} {r['combo']:<12} {r['steady']:8.1f} {r['worst']:8.1f} {g:>6} "
              f"{ratio:>10}")
    by = {r["combo"]: r for r in rows}
    print(f"fixed/float on the M4F: steady {by['m4f-fixed']['steady'] / by['m4f-float']['steady']:.2f}x, "
          f"on the host: steady {by['host-fixed']['steady'] / by['host-float']['steady']:.2f}x")
    failed = [r for r in rows if (r["combo"], r["where"]) in GOALS
              and r["worst"] > GOALS[(r["combo"], r["where"])]]
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"rows": rows, "goals": {f"{k[0]}@{k[1]}": v for k, v in GOALS.items()}}, f,
                  indent=2)
    print(f"results written to {args.json}")
    if failed:
        print("bench: over the instruction goal: " + ", ".join(r["combo"] for r in failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
