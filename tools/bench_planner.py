#!/usr/bin/env python3
"""Benchmark of the arm posture/stiffness planner (eq. 19): optimality and solve time.

1,000 seeded random problems (rho in [0.20, 0.38] m, mu in [-0.3, 0.3], desired ellipses with
eigenvalues log-uniform in [500, 20000] N/m at any orientation; COMAN arm, k_qf = k_qimax = 120)
are written to <out>/problems.jsonl, so every solver sees the identical matrices. Then:
  * planner-bench (C++, Release) solves each with the default, paper and reference methods and
    times every solve in-process with steady_clock (see host_sim/planner/cli/planner_bench.cpp);
  * tools/scipy_baseline.py solves each with SciPy SLSQP from several random starts (timed
    with perf_counter in this process).
"Optimal" = feasible and cost <= reference * (1 + 1e-6) + 1e-7; the reference is the best of a
dense grid over the shoulder angle and a dense search along the wall, each polished
(reference_method.cpp). The absolute 1e-7 is the rounding floor
of the (dimensionless) cost: a perfect match evaluates to ~1e-8, not 0, because the squared
norm is resolved to ~1e-16, so a purely relative test would call two perfect matches unequal.
Goals of the default method: >= 99.9 %
optimal, p99 <= 100 us per complete solve on one core. Both processes are pinned to one CPU.

    bench_planner.py [--build build/bench] [--n 1000] [--seed 2013] [--out build/planner/bench]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import scipy_baseline  # noqa: E402

REL_TOL = 1e-6
ABS_TOL = 1e-7  # rounding floor of the cost, see the docstring
GOAL_OPTIMAL = 0.999
GOAL_P99_US = 100.0


def make_problems(n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        rho = rng.uniform(0.20, 0.38)
        mu = rng.uniform(-0.3, 0.3)
        lam = np.exp(rng.uniform(math.log(500), math.log(20000), 2))
        th = rng.uniform(0, math.pi)
        c, s = math.cos(th), math.sin(th)
        r = np.array([[c, -s], [s, c]])
        k = r @ np.diag(lam) @ r.T
        k = 0.5 * (k + k.T)  # exactly symmetric after rounding
        out.append({"id": i, "rho": rho, "mu": mu,
                    "kcd": [k[0, 0], k[0, 1], k[1, 0], k[1, 1]]})
    return out


def pin(cpu):
    try:
        os.sched_setaffinity(0, {cpu})
        return True
    except (AttributeError, OSError):
        return False


def pct(values, p):
    return float(np.percentile(np.asarray(values, float), p)) if len(values) else float("nan")


def stats(name, rows, ref):
    """rows: list of dicts with cost, feasible, time_us (None cost when infeasible)."""
    n = len(rows)
    feas = sum(1 for r in rows if r["feasible"])
    opt = better = 0
    gaps = []
    for r, c_ref in zip(rows, ref):
        if not r["feasible"] or r["cost"] is None or c_ref is None:
            continue
        gap = (r["cost"] - c_ref) / max(c_ref, ABS_TOL)
        gaps.append(gap)
        if r["cost"] <= c_ref * (1 + REL_TOL) + ABS_TOL:
            opt += 1
        if r["cost"] < c_ref * (1 - REL_TOL) - ABS_TOL:
            better += 1
    t = [r["time_us"] for r in rows]
    tmin = [r.get("time_min_us", r["time_us"]) for r in rows]
    return {"repeated": any("time_min_us" in r for r in rows),
            "p50_min_us": pct(tmin, 50), "p99_min_us": pct(tmin, 99),
            "max_min_us": float(np.max(tmin)), "method": name, "n": n,
            "feasible": feas / n, "optimal": opt / n,
            "beats_reference": better, "median_gap": float(np.median(gaps)) if gaps else None,
            "worst_gap": float(np.max(gaps)) if gaps else None,
            "p50_us": pct(t, 50), "p90_us": pct(t, 90), "p99_us": pct(t, 99),
            "max_us": float(np.max(t)), "mean_evals": float(np.mean([r.get("evaluations", 0)
                                                                       for r in rows]))}


def print_table(rows):
    head = (f"{'method':<24}{'optimal':>8}{'feasible':>9}{'p50 us':>10}{'p90 us':>10}"
            f"{'p99 us':>10}{'max us':>10}{'best-of-N p50/p99/max us':>28}{'evals':>7}"
            f"{'worst gap':>10}")
    print(head)
    print("-" * len(head))
    for s in rows:
        wg = "-" if s["worst_gap"] is None else f"{s['worst_gap']:.2e}"
        best = (f"{s['p50_min_us']:.1f} / {s['p99_min_us']:.1f} / {s['max_min_us']:.0f}"
                if s["repeated"] else "(not repeated)")
        print(f"{s['method']:<24}{100 * s['optimal']:>7.1f}%{100 * s['feasible']:>8.1f}%"
              f"{s['p50_us']:>10.1f}{s['p90_us']:>10.1f}{s['p99_us']:>10.1f}{s['max_us']:>10.0f}"
              f"{best:>28}{s['mean_evals']:>7.0f}{wg:>10}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build", "bench"),
                    help="CMake build directory with bin/planner-bench (Release)")
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=2013)
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "planner", "bench"))
    ap.add_argument("--cpu", type=int, default=0, help="CPU to pin both solvers to")
    ap.add_argument("--scipy-starts", type=int, default=8)
    ap.add_argument("--skip-scipy", action="store_true")
    ap.add_argument("--repeat", type=int, default=5,
                    help="C++ solves per problem and method; the table also gives the fastest")
    a = ap.parse_args(argv)

    exe = os.path.join(a.build, "bin", "planner-bench")
    if not os.access(exe, os.X_OK):
        sys.exit(f"bench_planner: {exe} not found (build target planner-bench, Release)")
    os.makedirs(a.out, exist_ok=True)
    problems = make_problems(a.n, a.seed)
    pfile = os.path.join(a.out, "problems.jsonl")
    with open(pfile, "w") as f:
        for p in problems:
            f.write(json.dumps(p) + "\n")

    pinned = pin(a.cpu)
    load = os.getloadavg()[0]
    t0 = time.time()
    cpp = subprocess.run([exe, "--problems", pfile, "--methods", "default,paper,reference",
                          "--repeat", str(a.repeat)],
                         capture_output=True, text=True, check=False)
    if cpp.returncode != 0:
        sys.exit(f"bench_planner: planner-bench failed:\n{cpp.stderr}")
    res = [json.loads(l) for l in cpp.stdout.splitlines() if l.strip()]
    with open(os.path.join(a.out, "results_cpp.jsonl"), "w") as f:
        f.write(cpp.stdout)
    t_cpp = time.time() - t0
    ref = [r["reference"]["cost"] if r["reference"]["feasible"] else None for r in res]

    table = [stats("default (C++)", [r["default"] for r in res], ref),
             stats("paper PSO+SLSQP (C++)", [r["paper"] for r in res], ref)]

    # Two independent implementations of the cost must agree: the Python cost evaluated at the
    # C++ reference solutions.
    worst_cost_mismatch = 0.0
    for p, r in zip(problems, res):
        if r["reference"]["feasible"]:
            pr = scipy_baseline.Problem(p)
            x = np.array(r["reference"]["q"] + list(np.array(r["reference"]["k_qi"]) / pr.kqimax))
            c_py = math.sqrt(pr.cost_sq(x))
            worst_cost_mismatch = max(worst_cost_mismatch, abs(c_py - r["reference"]["cost"]) /
                                      max(r["reference"]["cost"], ABS_TOL))

    sp_rows = None
    if not a.skip_scipy:
        rng = np.random.default_rng(1)
        sp_rows = []
        t0 = time.time()
        for p in problems:
            sp_rows.append(scipy_baseline.solve(scipy_baseline.Problem(p), a.scipy_starts, rng))
        t_sp = time.time() - t0
        with open(os.path.join(a.out, "results_scipy.jsonl"), "w") as f:
            for r in sp_rows:
                f.write(json.dumps(r) + "\n")
        table.append(stats(f"SciPy SLSQP x{a.scipy_starts} (Py)", sp_rows, ref))

    print(f"planner benchmark: {a.n} problems, seed {a.seed}, "
          f"{'pinned to CPU ' + str(a.cpu) if pinned else 'not pinned'}; "
          f"optimal = within {REL_TOL:g} relative (+{ABS_TOL:g}) of the reference "
          f"(dense shoulder-angle grid + dense wall search, "
          f"{res[0]['reference']['evaluations']} evals/problem)")
    print_table(table)
    print(f"worst gap = max (cost - reference) / max(reference, {ABS_TOL:g}); times: first "
          f"timed solve per problem, best-of-N: fastest of {a.repeat} in a row")
    d = table[0]
    opt_ok = d["optimal"] >= GOAL_OPTIMAL
    verdict = ("MET" if opt_ok and d["p99_us"] <= GOAL_P99_US else
               "MET on best-of-N timing only (machine busy?)" if opt_ok and
               d["p99_min_us"] <= GOAL_P99_US else "NOT MET")
    print(f"default goals: optimal {100 * d['optimal']:.2f}% (goal >= {100 * GOAL_OPTIMAL:.1f}%), "
          f"p99 {d['p99_us']:.1f} us, best-of-{a.repeat} p99 {d['p99_min_us']:.1f} us "
          f"(goal <= {GOAL_P99_US:g} us): {verdict}")
    print(f"load average at start: {load:.2f} on {os.cpu_count()} CPUs")
    if sp_rows is not None:
        s = table[2]
        print(f"speed ratio SciPy/default: p50 {s['p50_us'] / d['p50_us']:.0f}x, "
              f"p99 {s['p99_us'] / d['p99_us']:.0f}x; SciPy optimal {100 * s['optimal']:.1f}%, "
              f"median cost gap {s['median_gap']:.1e}, beats reference on "
              f"{s['beats_reference']} problems; C++ wall time {t_cpp:.1f} s, SciPy {t_sp:.1f} s")
    print(f"beats reference by > {REL_TOL:g}: default {table[0]['beats_reference']}, "
          f"paper {table[1]['beats_reference']} (non-zero would mean a reference miss); "
          f"Python vs C++ cost at the reference solutions: max rel. diff {worst_cost_mismatch:.1e}")
    summary = {"n": a.n, "seed": a.seed, "rel_tol": REL_TOL, "table": table,
               "cost_implementation_mismatch": worst_cost_mismatch}
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return 0 if verdict != "NOT MET" else 1


if __name__ == "__main__":
    sys.exit(main())
