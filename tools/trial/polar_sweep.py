"""Omnidirectional push-survival sweep: survival against the push's direction and the wall's yaw.

    python -m tools.trial.polar_sweep [--base CONFIG] [--wall L] [--wall-yaws DEG[,DEG...]]
                                      [--directions DEG[,DEG...]] [--impulses GRID]
                                      [--push-duration S] [--point P] [--duration S]
                                      [--max-trials N] [--jobs N] [--timeout S] [--out DIR]
                                      [--force] [--quiet]

For every wall yaw Y (config wall.yaw_deg: the wall's normal at Y from +x, toward the robot's
left), push direction D (horizontal, D degrees off the wall's normal, positive toward the left:
the world direction Y + D) and impulse J two trials run, as in tools/trial/sweep.py: the arm
strategy and the stabilizer-only control, one push at 0.5 s with force J / push duration,
everything else from the base scenario (default tools/scenarios/paper.toml; its pushes are
removed). Eq. 1 is taken along the wall's normal (the lean estimate's capture point in the floor
plane), each arm plans for the wall's line in its own sagittal plane (host_sim/planner
sagittal_wall.hpp). The trials are sweep.py's (run_trial: one in-process wb-sim each).

Writes into DIR (default sweeps/polar-<base name>-<date>-<time>):

    polar.csv      one row per trial (sweep.csv's columns, the yaw and the direction first)
    polar.json     per yaw and direction, per strategy the largest survived impulse (every J' <= J
                   of the grid survived), the ratio arms / control, and the settings
    polar.md       the same as a Markdown table (tools/trial/README.md "Pushes from any
                   direction")
    polar.png      one polar panel per yaw: the largest survived impulse against the direction,
                   arms and control

and prints one line per yaw and direction. Exit status: 0 every trial ran; 1 some trial failed
or wb-sim is missing or its --check cannot answer; 2 bad option (named), checked before anything
runs or is created; 130 interrupted (what finished is written).
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import sys
import time
from pathlib import Path

from . import config as trial_config
from . import paths, runner
from . import sweep as sw

RESULT_FILES = ("polar.csv", "polar.json", "polar.md", "polar.png")
CSV_FIELDS = ("wall_yaw_deg", "off_normal_deg") + sw.CSV_FIELDS
YAW_RANGE = (-90.0, 90.0)   # config wall.yaw_deg
DIRECTION_RANGE = (-180.0, 180.0)


def parse_angles(text: str, option: str, lo: float, hi: float) -> list[float]:
    vals = []
    for part in (p.strip() for p in text.split(",")):
        if part:
            v = round(sw.parse_number(part, option), 9)
            if not lo <= v <= hi:
                raise sw.UsageError(f"{option}: {v:g} deg is not in [{lo:g}, {hi:g}]")
            vals.append(v)
    if not vals:
        raise sw.UsageError(f"{option}: {text!r} names no angle")
    return sorted(set(vals))


def plan(base: dict, wall: float, yaws, directions, impulses, push_s, duration,
         point: str) -> list[dict]:
    """Every trial's task, every config checked first (UsageError naming the option)."""
    x_star = base["trigger"]["x_star_m"]
    tasks = []
    for y in yaws:
        for d in directions:
            for J in impulses:
                for arms, strat in sw.STRATEGIES:
                    try:
                        cfg = sw.make_config(base, wall, x_star, J, push_s, arms, duration,
                                             point, wall_yaw_deg=y, off_normal_deg=d)
                    except trial_config.ConfigError as e:
                        raise sw.UsageError(f"yaw {y:g} deg, direction {d:g} deg, J = {J:g} N s:"
                                            f" {e}") from None
                    tasks.append({"wall_m": wall, "x_star_m": x_star, "impulse_Ns": J,
                                  "force_N": J / push_s, "arms": arms, "strategy": strat,
                                  "wall_yaw_deg": y, "off_normal_deg": d,
                                  "args": sw.trial_args(cfg)})
    return tasks


def summarize(results: list[dict], yaws, directions) -> list[dict]:
    """Per yaw and direction: each strategy's survival_stats and the ratio arms / control."""
    cases = []
    for y in yaws:
        for d in directions:
            e = {"wall_yaw_deg": y, "off_normal_deg": d}
            for _, strat in sw.STRATEGIES:
                rs = sorted((r for r in results if r.get("wall_yaw_deg") == y and
                             r.get("off_normal_deg") == d and r["strategy"] == strat),
                            key=lambda r: r["impulse_Ns"])
                e[strat] = sw.survival_stats(rs)
                e[strat]["trigger_fired"] = sum(1 for r in rs if r.get("trigger_time_s")
                                                is not None)
                e[strat]["hand_contacts"] = sum(1 for r in rs if r.get("contact_right_s")
                                                is not None or r.get("contact_left_s")
                                                is not None)
            a = e["arms"]["largest_survived_Ns"]
            c = e["stabilizer_only"]["largest_survived_Ns"]
            e["ratio"] = (a / c) if (a is not None and c) else None
            cases.append(e)
    return cases


def _fmt(v) -> str:
    return "none" if v is None else f"{v:g}"


def result_line(e: dict) -> str:
    a, c = e["arms"], e["stabilizer_only"]
    ratio = "n/a" if e["ratio"] is None else f"{e['ratio']:.2f}"
    return (f"wall yaw {e['wall_yaw_deg']:+g} deg, push {e['off_normal_deg']:+g} deg off its "
            f"normal: largest survived arms {_fmt(a['largest_survived_Ns'])} N s, stabilizer "
            f"only {_fmt(c['largest_survived_Ns'])} N s, ratio {ratio}; hands on the wall in "
            f"{a['hand_contacts']}/{a['trials']} arm trials"
            + (f"; {a['failed'] + c['failed']} FAILED" if a["failed"] + c["failed"] else ""))


def markdown(cases: list[dict], wall: float, push_s: float, point: str) -> str:
    lines = [f"L = {wall:g} m, one push ({sw.POINT_WORDS[point]}, {push_s:g} s) at 0.5 s; the "
             "largest survived impulse [N s] (every smaller one of the grid survived)", "",
             "| wall yaw [deg] | push off the normal [deg] | arms | stabilizer only | ratio | "
             "arm trials with a hand on the wall |",
             "|---:|---:|---:|---:|---:|---:|"]
    for e in cases:
        a, c = e["arms"], e["stabilizer_only"]
        ratio = "n/a" if e["ratio"] is None else f"{e['ratio']:.2f}"
        lines.append(f"| {e['wall_yaw_deg']:+g} | {e['off_normal_deg']:+g} | "
                     f"{_fmt(a['largest_survived_Ns'])} | {_fmt(c['largest_survived_Ns'])} | "
                     f"{ratio} | {a['hand_contacts']}/{a['trials']} |")
    return "\n".join(lines) + "\n"


def plot(path: Path, cases: list[dict], yaws, wall: float, push_s: float, point: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(yaws), figsize=(4.6 * len(yaws), 5.0), squeeze=False,
                             subplot_kw={"projection": "polar"})
    style = {"arms": dict(color="tab:blue", marker="o", ls="-"),
             "stabilizer_only": dict(color="tab:red", marker="s", ls="--", ms=5)}
    top = max([1.0] + [e[s]["largest_survived_Ns"] or 0 for e in cases
                       for _, s in sw.STRATEGIES])
    for ax, y in zip(axes[0], yaws):
        cs = sorted((e for e in cases if e["wall_yaw_deg"] == y),
                    key=lambda e: e["off_normal_deg"])
        for _, strat in sw.STRATEGIES:
            th = [math.radians(e["off_normal_deg"]) for e in cs]
            r = [e[strat]["largest_survived_Ns"] or 0.0 for e in cs]
            ax.plot(th, r, label=sw.LABELS[strat], **style[strat])
        # 0 deg (the push square to the wall, toward it) up; positive directions to the left,
        # as seen from above with the wall ahead
        ax.set_theta_zero_location("N")
        ax.set_theta_direction(1)
        grid = list(range(-150, 181, 30))
        # grid positions in [0, 360) (a negative one would cut the disc), labels signed
        ax.set_thetagrids([g % 360 for g in grid],
                          [f"{g:+d}\u00b0" if g not in (0, 180) else f"{g}\u00b0"
                           for g in grid], fontsize=8)
        ax.set_rlim(0, 1.1 * top)
        ax.set_title(f"wall yaw {y:+g} deg", fontsize=10)
        ax.grid(alpha=0.4)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=2, fontsize=9)
    fig.suptitle(f"Largest survived impulse [N s] against the push's direction off the wall's "
                 f"normal (up: toward the wall; left: toward the robot's left)\nL = {wall:g} m, "
                 f"{sw.POINT_WORDS[point]}, {push_s:g} s push", fontsize=10)
    fig.tight_layout(rect=(0, 0.06, 1, 0.92))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    doc = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="python -m tools.trial.polar_sweep", description=doc[0],
                                 epilog="\n\n".join(doc[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", default=str(sw.DEFAULT_BASE), metavar="CONFIG",
                    help="base scenario (default tools/scenarios/paper.toml); its pushes are "
                         "replaced by the sweep's one push")
    ap.add_argument("--wall", default="0.3", metavar="L",
                    help="wall distance in m along its normal (default 0.3)")
    ap.add_argument("--wall-yaws", default="0,30,-30", metavar="DEG[,DEG...]",
                    help="wall yaws in degrees (default 0,30,-30)")
    ap.add_argument("--directions", default="0,30,-30,60,-60,90,-90", metavar="DEG[,DEG...]",
                    help="push directions in degrees off the wall's normal, positive toward "
                         "the robot's left (default 0,30,-30,60,-60,90,-90)")
    ap.add_argument("--impulses", default="4:40:2", metavar="GRID",
                    help="push impulses in N s (sweep.py's GRID; default 4:40:2)")
    ap.add_argument("--push-duration", default="0.2", metavar="S",
                    help="push duration in s (default 0.2)")
    ap.add_argument("--point", default="both_shoulders",
                    choices=("both_shoulders", "right_shoulder", "left_shoulder", "trunk"),
                    help="where the push is applied (default both_shoulders)")
    ap.add_argument("--duration", default="3", metavar="S",
                    help="simulated seconds per trial (default 3)")
    ap.add_argument("--max-trials", default=str(sw.DEFAULT_MAX_TRIALS), metavar="N",
                    help=f"refuse a sweep of more trials (default {sw.DEFAULT_MAX_TRIALS})")
    ap.add_argument("--jobs", default=str(os.cpu_count() or 1), metavar="N",
                    help="parallel trials (default: the number of CPUs)")
    ap.add_argument("--timeout", default="600", metavar="S",
                    help="wall seconds one trial may take (default 600)")
    ap.add_argument("--out", metavar="DIR",
                    help="output folder (default sweeps/polar-<base name>-<date>-<time>)")
    ap.add_argument("--force", action="store_true", help="overwrite the results in --out")
    ap.add_argument("--quiet", action="store_true", help="no progress output")
    args = ap.parse_args(argv)

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"polar_sweep: {msg}", file=sys.stderr, flush=True)

    def usage(msg: str) -> int:
        print(f"polar_sweep: {msg}", file=sys.stderr)
        return 2

    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    try:
        cap = sw.parse_max_trials(args.max_trials)
        wall = round(sw.parse_number(args.wall, "--wall"), 9)
        yaws = parse_angles(args.wall_yaws, "--wall-yaws", *YAW_RANGE)
        directions = parse_angles(args.directions, "--directions", *DIRECTION_RANGE)
        cases = len(yaws) * len(directions)
        impulses = sw.parse_grid(args.impulses, walls=cases, max_trials=cap)
        push_s = sw.parse_number(args.push_duration, "--push-duration")
        if push_s <= 0:
            raise sw.UsageError(f"--push-duration: {push_s:g} must be positive")
        duration = sw.parse_number(args.duration, "--duration")
        if duration <= sw.PUSH_START_S:
            raise sw.UsageError(f"--duration: {duration:g} s must be after the push start "
                                f"({sw.PUSH_START_S} s)")
        jobs = sw.parse_jobs(args.jobs)
        timeout = sw.parse_timeout(args.timeout)
        base_path = Path(args.base)
        try:
            base = trial_config.load(base_path)
        except trial_config.ConfigError as e:
            raise sw.UsageError(f"--base: {e}") from None
        sw.check_base(base)
        tasks = plan(base, wall, yaws, directions, impulses, push_s, duration, args.point)
        out = (Path(args.out) if args.out
               else sw.ROOT / "sweeps" / f"polar-{base_path.stem}-{stamp}")
        try:
            paths.check_output_dir(out)
        except paths.OutputError as e:
            raise sw.UsageError(str(e)) from None
        existing = [n for n in RESULT_FILES if (out / n).exists()]
        if existing and not args.force:
            raise sw.UsageError(f"--out: {out} already holds results ({', '.join(existing)}): "
                                "choose another --out or pass --force to overwrite them")
    except sw.UsageError as e:
        return usage(str(e))

    b = runner.bin_dir()
    if not (b / "wb-sim").exists():
        print(f"polar_sweep: {b / 'wb-sim'} is missing: build first (make) or set WB_BIN",
              file=sys.stderr)
        return 1
    for t in tasks:
        t["bin"], t["timeout_s"] = str(b), timeout
    try:
        sw.check_walls(tasks)  # once per yaw
    except sw.UsageError as e:
        return usage(str(e))
    except sw.CheckFailed as e:
        print(f"polar_sweep: {e}", file=sys.stderr)
        return 1
    try:
        paths.make_output_dir(out)
    except paths.OutputError as e:
        return usage(str(e))

    pool = sw.LocalPool(jobs)
    say(f"{len(tasks)} trials ({len(yaws)} yaw(s) x {len(directions)} direction(s) x "
        f"{len(impulses)} impulses x 2 strategies) on the {pool.where}, binaries {b}")
    results: list[dict] = []
    failed = [0]
    rc = 0
    t0 = time.monotonic()
    prog = sw.Progress(len(tasks), args.quiet, "polar sweep")

    def on_result(r):
        results.append(r)
        if r.get("error") is not None:
            failed[0] += 1
            say(f"trial yaw {r.get('wall_yaw_deg'):g} direction {r.get('off_normal_deg'):g} "
                f"J = {r['impulse_Ns']:g} {r['strategy']} FAILED: {r['error']}")
        prog.update(failed[0])
    try:
        pool.run(tasks, on_result)
    except KeyboardInterrupt:
        print("polar_sweep: interrupted; writing the trials that finished", file=sys.stderr)
        rc = 130
    finally:
        prog.close()
        pool.close(cancel=rc == 130)
    wall_s = time.monotonic() - t0

    summary_cases = summarize(results, yaws, directions)
    rows = sorted(results, key=lambda r: (r["wall_yaw_deg"], r["off_normal_deg"],
                                          r["impulse_Ns"], not r["arms"]))
    sw.write_rows(out / "polar.csv", rows, CSV_FIELDS)
    (out / "polar.json").write_text(json.dumps({
        "base": str(base_path), "wall_m": wall, "impulses_Ns": impulses,
        "push": {"start_s": sw.PUSH_START_S, "duration_s": push_s, "point": args.point,
                 "direction": "horizontal, off_normal_deg from the wall's normal (positive "
                              "toward the robot's left)"},
        "duration_s": duration, "bin": str(b), "trials": len(results),
        "failed_trials": failed[0], "wall_time_s": round(wall_s, 2),
        "interrupted": rc == 130, "cases": summary_cases}, indent=2) + "\n")
    (out / "polar.md").write_text(markdown(summary_cases, wall, push_s, args.point))
    if results:
        plot(out / "polar.png", summary_cases, yaws, wall, push_s, args.point)
    for e in summary_cases:
        print(result_line(e))
    say(f"{len(results)} trials in {wall_s:.1f} s wall, {failed[0]} failed -> {out}")
    return sw.exit_status("polar_sweep", rc, failed[0], "polar.csv")


if __name__ == "__main__":
    sys.exit(main())
