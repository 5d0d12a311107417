#!/usr/bin/env python3
"""Benchmark of eq. 19 in 3-D (host_sim/planner, README "Eq. 19 in 3-D"): optimality and time.

planner-bench3 (C++, Release) draws N seeded random 3-D problems (random_problem3.hpp: the COMAN
arm, right and left alternating, a wall turned up to 40 deg and tilted up to 20 deg, rho
0.15-0.37 m, K_Cd eigenvalues 500-15,500 N/m along random axes, k_qimax 40-120 Nm/rad), solves
each with the default method (timed in-process with steady_clock, the fastest of --repeat) and
with the reference (a dense multistart in two charts, polished). "Optimal" = cost <= reference
* (1 + 1e-6) + 1e-7 (the 1e-7 rounding floor of bench_planner.py). Goals of the default method:
>= 99.9 % optimal, p99 <= 100 us per arm on one core (the process is pinned to one CPU).
Writes <out>/bench3.jsonl (one line per problem) and <out>/summary.json; exit 1 if a goal is
missed.

    bench_planner3.py [--build build/bench] [--n 1000] [--seed 2013] [--repeat 1] [--out DIR]
"""
import argparse
import json
import os
import subprocess
import sys

GOAL_OPTIMAL = 0.999
GOAL_P99_US = 100.0
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "bench"))
    ap.add_argument("--n", type=int, default=1000, help="problems")
    ap.add_argument("--seed", type=int, default=2013)
    ap.add_argument("--repeat", type=int, default=1, help="timed default solves per problem")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "planner", "bench3"))
    a = ap.parse_args()
    if a.n < 1 or a.repeat < 1:
        ap.error("--n and --repeat must be >= 1")
    exe = os.path.join(a.build, "bin", "planner-bench3")
    if not os.access(exe, os.X_OK):
        print(f"bench_planner3.py: --build: {exe} not found (build the planner-bench3 target)",
              file=sys.stderr)
        return 2
    cmd = [exe, "--count", str(a.n), "--seed", str(a.seed), "--repeat", str(a.repeat)]
    try:
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core, as the goal says
    except (AttributeError, OSError):
        pass
    r = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        print(f"bench_planner3.py: planner-bench3 failed ({r.returncode}): {r.stderr}",
              file=sys.stderr)
        return 2
    lines = [json.loads(l) for l in r.stdout.splitlines() if l.startswith("{")]
    rows = [l for l in lines if not l.get("summary")]
    summary = next(l for l in lines if l.get("summary"))
    beaten = sum(1 for l in rows if l["reference_status"] == "ok" and l["status"] == "ok"
                 and l["cost"] < l["reference_cost"] * (1 - 1e-6) - 1e-7)
    summary.update({"seed": a.seed, "repeat": a.repeat, "reference_beaten": beaten,
                    "goal_optimal": GOAL_OPTIMAL, "goal_p99_us": GOAL_P99_US})
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "bench3.jsonl"), "w") as f:
        f.write("\n".join(json.dumps(l) for l in rows) + "\n")
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    ok_opt = summary["optimal_share"] >= GOAL_OPTIMAL
    ok_time = summary["p99_us"] <= GOAL_P99_US
    print(f"eq. 19 in 3-D, {summary['compared']} of {a.n} problems with a reference optimum "
          f"(seed {a.seed}):")
    print(f"  default optimal {100 * summary['optimal_share']:.1f} % (goal >= "
          f"{100 * GOAL_OPTIMAL:.1f} %: {'met' if ok_opt else 'MISSED'}); reference beaten on "
          f"{beaten}")
    print(f"  default p50 {summary['p50_us']:.0f} us, p99 {summary['p99_us']:.0f} us, max "
          f"{summary['max_us']:.0f} us (goal p99 <= {GOAL_P99_US:.0f} us: "
          f"{'met' if ok_time else 'MISSED'})")
    print(f"  written: {a.out}/summary.json, bench3.jsonl")
    return 0 if ok_opt and ok_time else 1


if __name__ == "__main__":
    sys.exit(main())
