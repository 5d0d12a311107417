#!/usr/bin/env python3
"""Instructions per control step of the arm-joint core, on the target ISA and on the host.

Target: the bench images built by `make firmware` (build/firmware/qemu/<combo>/bench_step.elf)
run under QEMU with -icount shift=0 (1 ns of virtual time per instruction; see bench_step.c).
Host: tests/bench/bench_step_host.c under valgrind --tool=callgrind, the empty-step loop
subtracted. Both count instructions, which are repeatable on a noisy machine; the table gives
each figure as a ratio to its goal and the fixed/float ratio on the same ISA.

PIL (--pil-seconds, default 1; 0 skips it): a short paper trial with the four boards as the PIL
images under QEMU (tools/trial/pil.py), once per target: the instructions per control tick the
boards count themselves (SysTick under -icount shift=0: robot frames, step, telemetry and the
SLCAN/UART work of a tick; mean and worst over the four boards), and the trial's simulated
seconds per wall second against the same trial in-process.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tools.trial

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


def cut_trial(cfg: dict, seconds: float) -> dict:
    """The trial cut to `seconds`: every push that does not end by then is dropped, and so is a
    fault timed after it (wb-sim refuses both), whatever pushes and faults the scenario has."""
    cfg = dict(cfg)
    cfg["trial"] = dict(cfg["trial"], duration_s=seconds)
    cfg["push"] = [p for p in cfg["push"] if p["start_s"] + p["duration_s"] <= seconds]
    faults = dict(cfg["faults"])
    for key in ("planner_kill_s", "plant_stall_s", "board_restart_s"):
        if faults[key] >= seconds:
            faults[key] = -1.0
    if faults["board_kill_s"] >= seconds:
        faults["board_kill_s"], faults["board_kill_node"], faults["board_restart_s"] = -1.0, 0, -1.0
    cfg["faults"] = faults
    return cfg


def bench_pil(args) -> list[dict]:
    """Instructions per control tick of the PIL boards in a trial, and the trial's speed."""
    os.environ["WB_BIN"] = os.path.join(os.path.abspath(args.host_build), "bin")
    os.environ["WB_FW_BUILD"] = os.path.abspath(args.fw_build)
    from tools.trial import config, pil, runner
    cfg = cut_trial(config.load(str(Path(__file__).resolve().parent / "scenarios" / "paper.toml")),
                    args.pil_seconds)
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        def run(name, fn):
            d = Path(tmp) / name
            d.mkdir()
            (d / "config.toml").write_text(config.to_toml(cfg))
            t0 = time.monotonic()
            part = fn(d)
            return part, args.pil_seconds / (time.monotonic() - t0)
        print("bench: in-process trial ...", file=sys.stderr)
        _, inproc_speed = run("inproc", lambda d: runner.run_inside(cfg, d, "inproc"))
        for backend in ("fixed", "float"):
            cfg["trial"]["backend"] = backend
            why = pil.missing(backend)
            if why:
                sys.exit(f"bench: {why}")
            print(f"bench: PIL trial ({backend}) ...", file=sys.stderr)
            part, speed = run(backend, lambda d: pil.run_pil(cfg, d))
            boards = [n["board"] for n in part["pil"]["nodes"].values()]
            out.append({"target": part["pil"]["target"], "backend": backend,
                        "ticks": sum(b["ticks"] for b in boards),
                        "insn_per_tick_mean": sum(b["insn_per_tick"] for b in boards) / 4,
                        "insn_per_tick_max": max(b["insn_max"] for b in boards),
                        "sim_s_per_wall_s": speed, "inproc_sim_s_per_wall_s": inproc_speed})
    print()
    print(f"PIL boards in a {args.pil_seconds:g} s paper trial: instructions per control tick "
          "(the board's whole tick: robot frames, step, telemetry, SLCAN over the UART)")
    print(f"{'target':<26} {'mean':>8} {'max':>8} {'sim s/wall s':>13} {'vs in-process':>14}")
    for r in out:
        print(f"{r['target']:<26} {r['insn_per_tick_mean']:8.0f} {r['insn_per_tick_max']:8d} "
              f"{r['sim_s_per_wall_s']:13.3f} "
              f"{r['sim_s_per_wall_s'] / r['inproc_sim_s_per_wall_s']:13.2f}x")
    print(f"in-process (the same trial, boards inside wb-sim): {inproc_speed:.3f} sim s/wall s "
          "(wall time includes start-up)")
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fw-build", default="build/firmware", help="firmware build directory")
    ap.add_argument("--host-build", default="build/bench", help="non-sanitized host build")
    ap.add_argument("--steps", type=int, default=20000, help="steps per host measurement")
    ap.add_argument("--json", default="build/bench/core_bench.json", help="results file")
    ap.add_argument("--pil-seconds", type=float, default=1.0,
                    help="simulated seconds of the PIL trials (0: no PIL figures)")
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
    pil_rows = bench_pil(args) if args.pil_seconds > 0 else []
    failed = [r for r in rows if (r["combo"], r["where"]) in GOALS
              and r["worst"] > GOALS[(r["combo"], r["where"])]]
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"rows": rows, "pil": pil_rows, "goals": {f"{k[0]}@{k[1]}": v for k, v in GOALS.items()}}, f,
                  indent=2)
    print(f"results written to {args.json}")
    if failed:
        print("bench: over the instruction goal: " + ", ".join(r["combo"] for r in failed))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
