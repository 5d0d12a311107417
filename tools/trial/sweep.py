"""Push-survival sweep: many wall-push trials over push impulse and wall distance.

    python -m tools.trial.sweep [--base CONFIG] [--impulses GRID] [--push-duration S]
                                [--walls L[,L...]] [--duration S] [--refine STEP]
                                [--max-trials N] [--jobs N] [--cluster ADDRESS]
                                [--connect-timeout S] [--timeout S] [--out DIR] [--force]
                                [--quiet]

For every wall distance L and impulse J two trials run: the arm strategy (arms.enabled = true)
and the stabilizer-only control (arms.enabled = false). Each has one push (--point: both
shoulders by default, or one), toward the wall, starting at 0.5 s, with force J /
push_duration; everything else comes from the base scenario (default tools/scenarios/paper.toml),
whose own pushes are removed. The trigger is the base's eq. 1 at every L (its x*: the schema's
0.15 m, so theta_th = atan((L - x*) / h) follows L as the paper's eq. 1 says).

The trigger's accuracy per L (sweep.json "trigger"): a false trigger is a push the stabilizer
alone survives on which eq. 1 fires (the control's own trigger time: the planner runs with the
arms off too); a missed fall is a push the stabilizer alone does not survive and on which it does
not fire before the fall; a fall is saved when the arms survive a push the stabilizer alone does
not, too late when eq. 1 fires but the arms fall too.

Each trial is one `wb-sim --planner internal --transport inproc` process (no LCM log, no
report; the options come from tools/trial/runner.py sim_args, planner_args, board_kill_args and
fault_args), on the binaries of WB_BIN (default build/host/bin; a Release build is much faster
than the ASan debug build). The base's in-process faults (faults.frame_loss, faults.board_kill_*)
apply to every trial; what needs vcan (faults.planner_kill_s, faults.plant_stall_s,
trial.backend = "fixed") is refused; trial.transport and sim.max_speed are not used.
The trials run on a local process pool (--jobs, default the number of CPUs) or, with
--cluster ADDRESS, on a Dask distributed cluster (`distributed.Client(ADDRESS)`; `local`
starts a LocalCluster of --jobs single-threaded worker processes in-process). Ray is not
supported (Dask only). The same task function runs under both; on a remote cluster every worker
must see this repository and the WB_BIN folder at the same paths (a shared file system).

GRID: comma-separated values and START:STOP:STEP ranges (STOP included, STEP >= 1e-6), in N s,
e.g. `2:40:2` or `2:40:2,15,17`. --refine STEP (>= 1e-6) adds, after the first pass, the
impulses at STEP between the largest survived impulse of each strategy and the next one of the
grid (where survival changes), and runs those too. Every number on the command line is a JSON
number (no `1_0`, `nan`, `inf`, `.5`).

The planned work is bounded before anything is built or run: the trials of the grid (2 per wall
and impulse) plus the most --refine could add (its step in the widest gap of the grid, 0 to the
first impulse included, for both strategies at every wall) must not exceed --max-trials
(default 5000, at most 1,000,000); --jobs is at most 4 per CPU; --timeout is in (0, 86400] s.
Every wall distance's command line is checked once by `wb-sim --check` (e.g. x* < L) before
anything runs. With --cluster the scheduler is reached (--connect-timeout, default 10 s) before
the --out folder is made.

Writes into DIR (default sweeps/<base name>-<date>-<time>):

    sweep.csv      one row per trial: L, impulse, force, arms, fell, fall reason and time,
                   max torso and pelvis pitch, max lean (eq. 1), trigger time, hand contact
                   times, wall seconds, error
    sweep.json     per L and strategy the largest survived impulse (the largest J such that
                   every J' <= J of the grid survived) and the plain maximum survived, the
                   ratio arms / control, and the sweep's settings
    survival.png   survival (1 = did not fall) against impulse, one line per strategy, one
                   panel per L, the largest survived impulse of each marked

and prints one result line per L. A trial whose wb-sim fails (non-zero exit, timeout) is
recorded with its error in sweep.csv, counted, and never counts as survived.

Exit status: 0 every trial ran (whatever its outcome); 1 some trial failed, wb-sim is missing
or its --check cannot answer, or the --cluster scheduler cannot be reached (no folder is made);
2 bad option (a number that is not a JSON number, an empty or negative impulse grid, more
trials than --max-trials, a wall distance or push outside the config schema's range or refused
by wb-sim --check, a bad base config or one with vcan-only settings, an --out that cannot be a
folder or holds results without --force, a malformed --cluster address), all checked before
anything runs or is created; 130 interrupted (what finished is written).
"""
from __future__ import annotations

import argparse
import copy
import csv
import datetime
import importlib
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from . import config as trial_config
from . import paths, runner
from .run import vcan_only_settings

ROOT = runner.ROOT
DEFAULT_BASE = ROOT / "tools" / "scenarios" / "paper.toml"
PUSH_START_S = 0.5
RESULT_FILES = ("sweep.csv", "sweep.json", "survival.png")
STRATEGIES = ((True, "arms"), (False, "stabilizer_only"))
LABELS = {"arms": "arms on the wall", "stabilizer_only": "stabilizer only (control)"}
CSV_FIELDS = ("wall_m", "x_star_m", "impulse_Ns", "force_N", "arms", "fell", "fall_reason",
              "fall_time_s", "max_torso_pitch_rad", "max_pelvis_pitch_rad", "max_lean_rad",
              "trigger_time_s", "contact_right_s",
              "contact_left_s", "wall_time_s", "error")


# What a result carries of its task (the polar sweep adds the wall's yaw and the push's angle).
TASK_IDENTITY = ("wall_m", "x_star_m", "impulse_Ns", "force_N", "arms", "strategy",
                 "wall_yaw_deg", "off_normal_deg")


class UsageError(ValueError):
    """A bad option: exit status 2, the message names the option."""


# ---------------------------------------------------------------------------- options

# Numbers on the command line are JSON numbers (as in the configs and the programs' options):
# no '1_0', 'nan', 'inf', '0x10', '.5' or '5.'; ASCII digits only.
NUMBER = re.compile(r"-?(?:0|[1-9][0-9]*)(?:\.[0-9]+)?(?:[eE][+-]?[0-9]+)?")
INTEGER = re.compile(r"[0-9]+")
MIN_STEP_NS = 1e-6  # grid and --refine steps: impulses are kept to 1e-9 N s, so counts are exact
DEFAULT_MAX_TRIALS = 5000
MAX_TRIALS_CEILING = 1_000_000  # every task is planned in memory before the first one runs
MAX_TIMEOUT_S = 86400.0
JOBS_PER_CPU = 4  # --jobs at most this many per CPU: each job is a wb-sim process


def parse_number(text: str, option: str) -> float:
    """A JSON number, finite (UsageError naming the option otherwise)."""
    t = text.strip()
    if not NUMBER.fullmatch(t):
        raise UsageError(f"{option}: {text!r} is not a number (expected e.g. 2, 0.5, 1e-3)")
    v = float(t)
    if not math.isfinite(v):
        raise UsageError(f"{option}: {text!r} is not finite")
    return v


def parse_int(text: str, option: str) -> int:
    if not INTEGER.fullmatch(text.strip()):
        raise UsageError(f"{option}: {text!r} is not a whole number >= 0")
    return int(text)


def parse_max_trials(text: str) -> int:
    cap = parse_int(text, "--max-trials")
    if not 2 <= cap <= MAX_TRIALS_CEILING:
        raise UsageError(f"--max-trials: {cap} is not in 2..{MAX_TRIALS_CEILING:,} (every "
                         "trial is planned in memory before the first runs)")
    return cap


def parse_jobs(text: str) -> int:
    jobs = parse_int(text, "--jobs")
    cpus = os.cpu_count() or 1
    if not 1 <= jobs <= JOBS_PER_CPU * cpus:
        raise UsageError(f"--jobs: {jobs} is not in 1..{JOBS_PER_CPU * cpus} ({JOBS_PER_CPU} "
                         f"x the {cpus} CPUs: each job is a wb-sim process)")
    return jobs


def parse_timeout(text: str) -> float:
    timeout = parse_number(text, "--timeout")
    if not 0 < timeout <= MAX_TIMEOUT_S:
        raise UsageError(f"--timeout: {timeout:g} s is not in (0, {MAX_TIMEOUT_S:g}]")
    return timeout


def _count(n: float) -> str:
    return f"{n:,.0f}" if n < 1e15 else f"{n:.3g}" if math.isfinite(n) else "uncountably many"


def plan_size_error(option: str, trials: float, detail: str, cap: int) -> UsageError:
    n = _count(trials)
    return UsageError(f"{option}: {n} trials planned ({detail}), more than --max-trials {cap:,}: "
                      f"raise --max-trials (at most {MAX_TRIALS_CEILING:,}) or plan fewer")


def parse_grid(text: str, option: str = "--impulses", walls: int = 1,
               max_trials: int = DEFAULT_MAX_TRIALS) -> list[float]:
    """'2:40:2,15,17' -> sorted unique values; STOP included; rounded to 1e-9.

    Every range is counted before it is built: a grid of more than max_trials trials (2 per
    impulse and wall) is refused, however it is written."""
    limit = max_trials // (2 * walls)  # impulses

    def too_many(n: float) -> UsageError:
        what = f"at least {_count(n)}"
        return plan_size_error(option, 2 * walls * n,
                               f"{what} impulses x {walls} wall(s) x 2 strategies", max_trials)
    vals: set[float] = set()
    for part in (p.strip() for p in text.split(",")):
        if not part:
            continue
        if ":" in part:
            bits = part.split(":")
            if len(bits) != 3:
                raise UsageError(f"{option}: {part!r} is not START:STOP:STEP")
            a, b, s = (parse_number(x, f"{option} {part!r}") for x in bits)
            if s <= 0:
                raise UsageError(f"{option}: step of {part!r} must be positive")
            if s < MIN_STEP_NS:
                raise UsageError(f"{option}: step of {part!r} is below {MIN_STEP_NS:g} N s")
            q = (b - a) / s  # may overflow to inf (0:1e300:1e-6): too many, not a crash
            if not math.isfinite(q) or q + 1 > limit:
                raise too_many(q + 1)
            n = math.floor(q + 1e-9)
            vals.update(round(a + i * s, 9) for i in range(n + 1))
        else:
            vals.add(round(parse_number(part, option), 9))
        if len(vals) > limit:
            raise too_many(len(vals))
    if not vals:
        raise UsageError(f"{option}: the grid {text!r} is empty")
    out = sorted(vals)
    if out[0] < 0:
        raise UsageError(f"{option}: negative impulse {out[0]:g} N s (impulses are >= 0)")
    return out


def parse_walls(text: str) -> list[float]:
    vals = []
    for part in (p.strip() for p in text.split(",")):
        if part:
            vals.append(round(parse_number(part, "--walls"), 9))
    if not vals:
        raise UsageError(f"--walls: {text!r} names no wall distance")
    return sorted(set(vals))


def refine_bound(impulses: list[float], walls: int, step: float) -> tuple[int, float]:
    """(the most trials --refine STEP can add, the widest gap it may fill): survival changes
    between two neighbours of the grid (or between 0 and the first impulse); per wall each
    strategy fills one such gap with its impulses, each run by both strategies."""
    gap = max([impulses[0]] + [b - a for a, b in zip(impulses, impulses[1:])])
    per_gap = max(0, math.floor(gap / step - 1e-9))
    return walls * 2 * per_gap * 2, gap


def _option_of(msg: str) -> str:
    """The sweep option behind a config field named in a ConfigError."""
    if msg.startswith("wall."):
        return "--walls"
    if msg.startswith("trigger.x_star_m"):
        return "--walls (eq. 1 needs x* < L)"
    if msg.startswith("push[0].force_n"):
        return "--impulses (force = J / push duration)"
    if msg.startswith("push[0].duration_s"):
        return "--push-duration"
    if msg.startswith("trial.duration_s") or msg.startswith("push[0].start_s"):
        return "--duration"
    if msg.startswith("push"):
        return "--impulses / --push-duration"
    return "--base"


def push_direction(wall_yaw_deg: float, off_normal_deg: float) -> list[float]:
    """The horizontal push direction at off_normal_deg from the wall's normal (positive toward
    the robot's left), for a wall whose normal is at wall_yaw_deg from +x (config wall.yaw_deg).
    [1, 0, 0] exactly for 0 and 0."""
    if wall_yaw_deg == 0 and off_normal_deg == 0:
        return [1.0, 0.0, 0.0]
    a = math.radians(wall_yaw_deg + off_normal_deg)
    return [math.cos(a), math.sin(a), 0.0]


def make_config(base: dict, wall: float, x_star: float, impulse: float, push_s: float,
                arms: bool, duration: float | None, point: str = "both_shoulders",
                wall_yaw_deg: float | None = None, off_normal_deg: float | None = None) -> dict:
    """The expanded config of one trial (ConfigError if out of the schema). `base` is the
    expanded base config (config.load: expanding it again changes nothing). By default the
    base's wall and a push along +x (the paper's); with wall_yaw_deg or off_normal_deg (the
    polar sweep) the wall turned wall_yaw_deg (None: the base's yaw) and a horizontal push
    off_normal_deg from its normal (push_direction)."""
    raw = copy.deepcopy(base)
    raw.setdefault("trial", {})
    if duration is not None:
        raw["trial"]["duration_s"] = duration
    raw.setdefault("wall", {})["distance_m"] = wall
    direction = [1.0, 0.0, 0.0]
    if wall_yaw_deg is not None or off_normal_deg is not None:
        if wall_yaw_deg is not None:
            raw["wall"]["yaw_deg"] = wall_yaw_deg
        direction = push_direction(raw["wall"].get("yaw_deg", 0.0), off_normal_deg or 0.0)
    raw.setdefault("trigger", {})["x_star_m"] = x_star
    raw.setdefault("arms", {})["enabled"] = arms
    raw["push"] = [{"start_s": PUSH_START_S, "duration_s": push_s,
                    "force_n": impulse / push_s,
                    "direction": direction,
                    "point": point}]
    return trial_config.expand(raw)


def trial_args(cfg: dict) -> list[str]:
    """wb-sim's options of one in-process trial: the trial, the planner and the base's faults
    that exist in-process (frame loss, a board's power); vcan-only ones are refused
    (check_base)."""
    return (runner.sim_args(cfg) + runner.planner_args(cfg) + runner.board_kill_args(cfg)
            + runner.fault_args(cfg))


def check_base(base: dict) -> None:
    """UsageError for what the base sets that an in-process trial cannot do."""
    bad = vcan_only_settings(base)
    if bad:
        raise UsageError(f"--base: the sweep runs in-process trials: {bad[0]}")


def plan(base: dict, walls, impulses, push_s, duration,
         point: str = "both_shoulders") -> list[dict]:
    """Every trial's task (argv and identity), checking every config first."""
    x_star = base["trigger"]["x_star_m"]  # eq. 1 as the base states it, at every L
    tasks = []
    for L in walls:
        for J in impulses:
            for arms, strat in STRATEGIES:
                try:
                    cfg = make_config(base, L, x_star, J, push_s, arms, duration, point)
                except trial_config.ConfigError as e:
                    raise UsageError(f"{_option_of(str(e))}: L = {L:g} m, J = {J:g} N s: "
                                     f"{e}") from None
                tasks.append({"wall_m": L, "x_star_m": x_star, "impulse_Ns": J,
                              "force_N": J / push_s, "arms": arms, "strategy": strat,
                              "theta_th_rad": trial_config.theta_threshold(cfg),
                              "args": trial_args(cfg)})
    return tasks


def sim_argv(task: dict, summary: Path) -> list[str]:
    """The wb-sim command line of a trial (run_trial runs it, check_walls checks it)."""
    return [str(Path(task["bin"]) / "wb-sim"), "--planner", "internal", "--transport",
            "inproc", "--quiet", "--summary", str(summary)] + task["args"]


class CheckFailed(RuntimeError):
    """wb-sim --check could not answer (not a refusal): exit status 1."""


def check_walls(tasks: list[dict]) -> None:
    """Asks wb-sim (--check: its own rules; nothing opened, started or written) whether it
    accepts the sweep's command line, once per wall distance (what the schema cannot see, such
    as x* < L). UsageError naming the option for a refusal, CheckFailed otherwise."""
    seen = set()
    for t in tasks:
        key = (t["wall_m"], t.get("wall_yaw_deg"))  # the polar sweep turns the wall too
        if key in seen:
            continue
        seen.add(key)
        argv = sim_argv(t, Path(tempfile.gettempdir()) / "wb-sweep-check.json") + ["--check"]
        try:
            r = subprocess.run(argv, capture_output=True, text=True, stdin=subprocess.DEVNULL,
                               timeout=60)
        except (OSError, subprocess.TimeoutExpired) as e:
            raise CheckFailed(f"wb-sim --check: {e}") from None
        if r.returncode == 0:
            continue
        msg = (r.stderr.strip() or r.stdout.strip() or f"exit status {r.returncode}")
        msg = msg.splitlines()[-1].removeprefix("wb-sim: ").split(" (see wb-sim --help)")[0]
        if r.returncode != 2:
            raise CheckFailed(f"wb-sim --check failed (exit status {r.returncode}): {msg}")
        opt = msg.split(":")[0].split("=")[0].strip()
        field = runner.OPTION_FIELDS.get(opt)
        raise UsageError(f"{_option_of(field) if field else '--base'}: L = {t['wall_m']:g} m: "
                         f"wb-sim refuses it: {msg}")


# ---------------------------------------------------------------------------- the task

def run_trial(task: dict) -> dict:
    """One trial: wb-sim in a temporary folder; returns the task's identity and outcome.

    Self-contained (runs in a pool process or a Dask worker): never raises for a failed trial,
    it returns the error."""
    t0 = time.monotonic()
    out = {k: task[k] for k in TASK_IDENTITY if k in task}
    out.update(fell=None, fall_reason=None, fall_time_s=None, max_torso_pitch_rad=None,
               max_pelvis_pitch_rad=None, max_lean_rad=None,
               trigger_time_s=None, contact_right_s=None, contact_left_s=None, error=None)
    with tempfile.TemporaryDirectory(prefix="wb-sweep-") as d:
        summary = Path(d) / "summary.json"
        argv = sim_argv(task, summary)
        try:
            r = subprocess.run(argv, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, timeout=task["timeout_s"])
            if r.returncode != 0:
                tail = r.stderr.decode(errors="replace").strip().splitlines()[-3:]
                how = (f"killed by signal {-r.returncode}" if r.returncode < 0
                       else f"exit status {r.returncode}")
                out["error"] = f"wb-sim {how}: " + " | ".join(tail)
            else:
                s = json.loads(summary.read_text())
                sim, pl = s.get("sim") or {}, s.get("planner") or {}
                contact = pl.get("contact_time_s") or {}
                out.update(fell=bool(sim.get("fell")), fall_reason=sim.get("fall_reason"),
                           fall_time_s=sim.get("fall_time_s"),
                           max_torso_pitch_rad=sim.get("max_torso_pitch_rad"),
                           max_pelvis_pitch_rad=sim.get("max_pelvis_pitch_rad"),
                           max_lean_rad=pl.get("max_lean_rad"),
                           trigger_time_s=pl.get("trigger_time_s"),
                           contact_right_s=contact.get("right"),
                           contact_left_s=contact.get("left"))
        except subprocess.TimeoutExpired:
            out["error"] = f"wb-sim did not finish within {task['timeout_s']} s"
        except (OSError, ValueError) as e:
            out["error"] = f"{type(e).__name__}: {e}"
    out["wall_time_s"] = round(time.monotonic() - t0, 3)
    return out


def _task_function():
    # By reference to the importable module (also when run as __main__), so that pool and
    # Dask workers import it instead of unpickling a __main__ function.
    return importlib.import_module("tools.trial.sweep").run_trial


# ---------------------------------------------------------------------------- executors

class Progress:
    def __init__(self, total: int, quiet: bool, desc: str):
        self.n, self.total, self.quiet, self.bar = 0, total, quiet, None
        if quiet:
            return
        try:
            from tqdm import tqdm
            self.bar = tqdm(total=total, desc=desc, unit="trial", file=sys.stderr,
                            dynamic_ncols=True)
        except ImportError:
            self.desc = desc

    def update(self, failed: int) -> None:
        self.n += 1
        if self.quiet:
            return
        if self.bar is not None:
            self.bar.set_postfix(failed=failed, refresh=False)
            self.bar.update(1)
        else:
            print(f"\r{self.desc}: {self.n}/{self.total} trials, {failed} failed",
                  end="" if self.n < self.total else "\n", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class LocalPool:
    def __init__(self, jobs: int):
        from concurrent.futures import ProcessPoolExecutor
        self.ex = ProcessPoolExecutor(max_workers=jobs)
        self.where = f"local process pool, {jobs} workers"

    def run(self, tasks, on_result):
        from concurrent.futures import as_completed
        fn = _task_function()
        futs = {self.ex.submit(fn, t): t for t in tasks}
        for f in as_completed(futs):
            on_result(_result_of(f, futs[f]))

    def close(self, cancel: bool = False):
        self.ex.shutdown(wait=not cancel, cancel_futures=cancel)


def cluster_address(address: str) -> tuple[str, str, int] | None:
    """(scheme, host, port) of a --cluster scheduler address, None for 'local'; UsageError for
    one distributed cannot parse (checked before anything runs, without a Client)."""
    if address == "local":
        return None
    from distributed.comm.addressing import get_address_host_port, parse_address
    try:
        scheme = parse_address(address)[0]
        host, port = get_address_host_port(address)
    except ValueError as e:
        raise UsageError(f"--cluster: {address!r}: {e}") from None
    if not 0 < port < 65536:
        raise UsageError(f"--cluster: {address!r}: port {port} is not in 1..65535")
    return scheme, host, port


class DaskPool:
    def __init__(self, address: str, jobs: int, connect_timeout_s: float = 10.0):
        import logging

        from distributed import Client, LocalCluster
        self.cluster = None
        if address == "local":
            self.cluster = LocalCluster(n_workers=jobs, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            self.where = f"Dask LocalCluster, {jobs} workers"
        else:
            scheme, host, port = cluster_address(address)
            if scheme in ("tcp", "tls", "ws", "wss"):
                # Is anybody there? A refused port fails at once here, where Client would
                # retry until its timeout, and a Client that failed to connect can hang the
                # next one at garbage collection (distributed's loop runner).
                import socket
                socket.create_connection((host, port), timeout=connect_timeout_s).close()
            self.client = Client(address, timeout=connect_timeout_s)  # OSError: no scheduler
            n = len(self.client.scheduler_info().get("workers", {}))
            self.where = f"Dask cluster {address}, {n} workers"

    def run(self, tasks, on_result):
        from distributed import as_completed
        fn = _task_function()
        futs = self.client.map(fn, tasks, pure=False)
        index = {f.key: t for f, t in zip(futs, tasks)}
        for f in as_completed(futs):
            on_result(_result_of(f, index[f.key]))

    def close(self, cancel: bool = False):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def _result_of(fut, task) -> dict:
    """A future's result; a worker-side exception becomes a failed trial, not a lost one."""
    try:
        return fut.result()
    except Exception as e:  # noqa: BLE001 (a crashed worker, a lost Dask task)
        r = {k: task[k] for k in TASK_IDENTITY if k in task}
        r.update(fell=None, error=f"task failed: {type(e).__name__}: {e}", wall_time_s=None)
        return r


# ---------------------------------------------------------------------------- results

def survived(r: dict) -> bool:
    return r.get("error") is None and r.get("fell") is False


def trigger_accuracy(control: list[dict], arms: list[dict]) -> dict:
    """Eq. 1 judged by the stabilizer-only control at the same pushes (see the module doc)."""
    by_j = {r["impulse_Ns"]: r for r in arms}
    out = {"false_triggers": [], "missed_falls": [], "saved": [], "too_late": []}
    for r in sorted(control, key=lambda r: r["impulse_Ns"]):
        if r.get("error") is not None:
            continue
        j, trig = r["impulse_Ns"], r.get("trigger_time_s")
        if survived(r):
            if trig is not None:
                out["false_triggers"].append(j)
            continue
        if trig is None or (r.get("fall_time_s") is not None and trig >= r["fall_time_s"]):
            out["missed_falls"].append(j)
        a = by_j.get(j)
        if a is not None and a.get("error") is None:
            out["saved" if survived(a) else "too_late"].append(j)
    out["counts"] = {k: len(v) for k, v in out.items()}
    return out


def survival_stats(rs: list[dict]) -> dict:
    """One strategy's trials of one case, sorted by impulse: the largest survived impulse
    (every J' <= J survived), the plain maximum survived, the first fall, counts."""
    largest = None
    for r in rs:
        if not survived(r):
            break
        largest = r["impulse_Ns"]
    ok = [r["impulse_Ns"] for r in rs if survived(r)]
    return {
        "largest_survived_Ns": largest,
        "max_survived_Ns": max(ok) if ok else None,
        "first_fell_Ns": next((r["impulse_Ns"] for r in rs if not survived(r)), None),
        "survived": len(ok), "trials": len(rs),
        "failed": sum(1 for r in rs if r.get("error") is not None),
    }


def summarize(results: list[dict], walls) -> dict:
    """Per L and strategy: the largest survived impulse (every J' <= J survived), the plain
    maximum survived, counts; and the ratio arms / control of the largest survived."""
    per_wall = {}
    for L in walls:
        entry = {"wall_m": L}
        for _, strat in STRATEGIES:
            rs = sorted((r for r in results if r["wall_m"] == L and r["strategy"] == strat),
                        key=lambda r: r["impulse_Ns"])
            entry[strat] = survival_stats(rs)
            if rs:
                entry["x_star_m"] = rs[0]["x_star_m"]
        entry["trigger"] = trigger_accuracy(
            [r for r in results if r["wall_m"] == L and r["strategy"] == "stabilizer_only"],
            [r for r in results if r["wall_m"] == L and r["strategy"] == "arms"])
        a = entry["arms"]["largest_survived_Ns"]
        c = entry["stabilizer_only"]["largest_survived_Ns"]
        entry["ratio"] = (a / c) if (a is not None and c) else None
        entry["goal_ratio_2_met"] = entry["ratio"] is not None and entry["ratio"] >= 2.0
        per_wall[f"{L:g}"] = entry
    return per_wall


def result_line(e: dict) -> str:
    a, c = e["arms"], e["stabilizer_only"]

    def fmt(v):
        return "none" if v is None else f"{v:g} N s"
    ratio = "n/a" if e["ratio"] is None else f"{e['ratio']:.2f}"
    tc = e["trigger"]["counts"]
    return (f"L = {e['wall_m']:g} m (x* = {e.get('x_star_m', float('nan')):g} m): largest "
            f"survived impulse arms {fmt(a['largest_survived_Ns'])} (max "
            f"{fmt(a['max_survived_Ns'])}), stabilizer only {fmt(c['largest_survived_Ns'])} "
            f"(max {fmt(c['max_survived_Ns'])}); ratio {ratio}; eq. 1: "
            f"{tc['false_triggers']} false triggers, {tc['missed_falls']} missed falls, "
            f"{tc['saved']} falls saved, {tc['too_late']} too late"
            + (f"; {a['failed'] + c['failed']} trials FAILED" if a["failed"] + c["failed"]
               else ""))


def write_rows(path: Path, rows: list[dict], fields) -> None:
    """Results as CSV: None as '', booleans as 0/1 (read_csv reads them back)."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else
                            int(r[k]) if isinstance(r.get(k), bool) else r[k])
                        for k in fields})


def write_csv(path: Path, results: list[dict]) -> None:
    rows = sorted(results, key=lambda r: (r["wall_m"], r["impulse_Ns"], not r["arms"]))
    write_rows(path, rows, CSV_FIELDS)


def read_csv(path: Path) -> list[dict]:
    """sweep.csv back as dicts (numbers as floats, arms/fell as bools, '' as None)."""
    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            r = {}
            for k, v in row.items():
                if v == "":
                    r[k] = None
                elif k in ("arms", "fell"):
                    r[k] = v == "1"
                elif k in ("fall_reason", "error"):
                    r[k] = v
                else:
                    r[k] = float(v)
            out.append(r)
    return out


POINT_WORDS = {"both_shoulders": "both shoulders", "right_shoulder": "right shoulder",
               "left_shoulder": "left shoulder", "trunk": "trunk"}


def plot(path: Path, results: list[dict], per_wall: dict, push_s: float,
         point: str = "both_shoulders") -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    walls = list(per_wall.values())
    fig, axes = plt.subplots(len(walls), 1, figsize=(8, 2.6 * len(walls) + 0.6), squeeze=False,
                             sharex=True)
    style = {"arms": dict(color="tab:blue", marker="o", ls="-"),
             "stabilizer_only": dict(color="tab:red", marker="s", ls="--", ms=5)}
    for ax, e in zip(axes[:, 0], walls):
        for _, strat in STRATEGIES:
            rs = sorted((r for r in results if r["wall_m"] == e["wall_m"] and
                         r["strategy"] == strat), key=lambda r: r["impulse_Ns"])
            ok = [r for r in rs if r.get("error") is None]
            dy = 0.02 if strat == "arms" else -0.02  # both lines stay visible where equal
            ax.plot([r["impulse_Ns"] for r in ok], [(1 if survived(r) else 0) + dy for r in ok],
                    label=LABELS[strat], **style[strat])
            bad = [r for r in rs if r.get("error") is not None]
            if bad:
                ax.plot([r["impulse_Ns"] for r in bad], [0.5] * len(bad), "kx", ms=8,
                        label=f"{LABELS[strat]}: trial failed")
            j = e[strat]["largest_survived_Ns"]
            if j is not None:
                ax.axvline(j, color=style[strat]["color"], ls=":", lw=1.5)
                ax.annotate(f"{j:g} N s", (j, 0.5 if strat == "arms" else 0.25),
                            xytext=(4, 0), textcoords="offset points",
                            color=style[strat]["color"], fontsize=9)
        ratio = "" if e["ratio"] is None else f", ratio {e['ratio']:.2f}"
        ax.set_title(f"L = {e['wall_m']:g} m, x* = {e.get('x_star_m', float('nan')):g} m"
                     f"{ratio}", fontsize=10)
        ax.set_yticks([0, 1], ["fell", "survived"])
        ax.set_ylim(-0.15, 1.15)
        ax.grid(alpha=0.3)
        ax.legend(loc="center right", fontsize=8)
    axes[-1, 0].set_xlabel(f"push impulse J [N s] ({POINT_WORDS[point]}, {push_s:g} s, "
                           f"force J / {push_s:g} s)")
    fig.suptitle("Push survival: arms on the wall vs stabilizer only "
                 "(dotted: largest survived impulse;\nlines offset by +-0.02 for visibility)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def refine_tasks(results, tasks, step, make_task, max_new: int | None = None) -> list[dict]:
    """The impulses at `step` strictly between each strategy's largest survived impulse and
    the next grid impulse (where survival changes), for both strategies (the comparison stays
    on one grid). Counted before anything is built: more than max_new new trials is a
    UsageError (main bounds it beforehand with refine_bound, so this is a backstop)."""
    done = {(t["wall_m"], t["impulse_Ns"]) for t in tasks}
    walls = sorted({t["wall_m"] for t in tasks})
    gaps = []
    for L, e in summarize(results, walls).items():
        for _, strat in STRATEGIES:
            lo, hi = e[strat]["largest_survived_Ns"], e[strat]["first_fell_Ns"]
            if hi is None:
                continue
            lo = 0.0 if lo is None else lo
            gaps.append((e["wall_m"], lo, hi, math.floor((hi - lo) / step - 1e-9)))
    n_new = 2 * sum(max(0, n) for *_, n in gaps)
    if max_new is not None and n_new > max_new:
        raise UsageError(f"--refine: {n_new:,} more trials, above the {max_new:,} --max-trials "
                         "leaves")
    extra = set()
    for L, lo, hi, n in gaps:
        for i in range(1, n + 1):
            J = round(lo + i * step, 9)
            if lo < J < hi and (L, J) not in done:
                extra.add((L, J))
    return [t for (L, J) in sorted(extra) for t in make_task(L, J)]


# ---------------------------------------------------------------------------- main

def main(argv: list[str] | None = None) -> int:
    doc = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="python -m tools.trial.sweep", description=doc[0],
                                 epilog="\n\n".join(doc[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    # Numbers are taken as strings and parsed strictly (parse_number), not by float()/int().
    ap.add_argument("--base", default=str(DEFAULT_BASE), metavar="CONFIG",
                    help="base scenario (default tools/scenarios/paper.toml); its pushes are "
                         "replaced by the sweep's one push")
    ap.add_argument("--impulses", default="4:40:2", metavar="GRID",
                    help="push impulses in N s: values and START:STOP:STEP ranges, "
                         "comma-separated (default 4:40:2)")
    ap.add_argument("--push-duration", default="0.2", metavar="S",
                    help="push duration in s (default 0.2); force = J / duration")
    ap.add_argument("--walls", default="0.3", metavar="L[,L...]",
                    help="wall distances in m (default 0.3); eq. 1 keeps the base's x* "
                         "(the schema's 0.15 m) at every L")
    ap.add_argument("--point", default="both_shoulders",
                    choices=("both_shoulders", "right_shoulder", "left_shoulder", "trunk"),
                    help="where the push is applied (default both_shoulders)")
    ap.add_argument("--duration", default="3", metavar="S",
                    help="simulated seconds per trial (default 3; a fallen trial ends "
                         "trial.stop_after_fall_s after the fall)")
    ap.add_argument("--refine", default=None, metavar="STEP",
                    help="second pass at STEP N s where survival changes (default: none; "
                         f"STEP >= {MIN_STEP_NS:g}; what it can add counts in --max-trials)")
    ap.add_argument("--max-trials", default=str(DEFAULT_MAX_TRIALS), metavar="N",
                    help=f"refuse a sweep that plans more trials than this (default "
                         f"{DEFAULT_MAX_TRIALS}, at most {MAX_TRIALS_CEILING}), --refine's "
                         "worst case included")
    ap.add_argument("--jobs", default=str(os.cpu_count() or 1), metavar="N",
                    help="parallel trials: pool processes or LocalCluster workers "
                         f"(default: the number of CPUs; at most {JOBS_PER_CPU} per CPU)")
    ap.add_argument("--cluster", metavar="ADDRESS",
                    help="run on a Dask distributed cluster (scheduler address, e.g. "
                         "tcp://host:8786; 'local': a LocalCluster in-process). Dask only, "
                         "no Ray")
    ap.add_argument("--connect-timeout", default="10", metavar="S",
                    help="seconds to wait for the --cluster scheduler (default 10)")
    ap.add_argument("--out", metavar="DIR", help="output folder (default "
                    "sweeps/<base name>-<date>-<time>)")
    ap.add_argument("--force", action="store_true", help="overwrite the results in --out")
    ap.add_argument("--timeout", default="600", metavar="S",
                    help=f"wall seconds one trial may take (default 600, at most "
                         f"{MAX_TIMEOUT_S:g})")
    ap.add_argument("--quiet", action="store_true", help="no progress bar or messages "
                    "(the result lines are still printed)")
    args = ap.parse_args(argv)

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"sweep: {msg}", file=sys.stderr, flush=True)

    def usage(msg: str) -> int:
        print(f"sweep: {msg}", file=sys.stderr)
        return 2

    # ---- everything checked before anything runs or is created
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    try:
        cap = parse_max_trials(args.max_trials)
        walls = parse_walls(args.walls)
        if 2 * len(walls) > cap:
            raise plan_size_error("--walls", 2 * len(walls), f"{len(walls)} wall(s) x at least "
                                  "1 impulse x 2 strategies", cap)
        impulses = parse_grid(args.impulses, walls=len(walls), max_trials=cap)
        n_trials = 2 * len(walls) * len(impulses)
        push_s = parse_number(args.push_duration, "--push-duration")
        if push_s <= 0:
            raise UsageError(f"--push-duration: {push_s:g} must be positive")
        duration = parse_number(args.duration, "--duration")
        if duration <= PUSH_START_S:
            raise UsageError(f"--duration: {duration:g} s must be after the push start "
                             f"({PUSH_START_S} s)")
        refine = None
        if args.refine is not None:
            refine = parse_number(args.refine, "--refine")
            if refine < MIN_STEP_NS:
                raise UsageError(f"--refine: {refine:g} is below {MIN_STEP_NS:g} N s")
            n_refine, gap = refine_bound(impulses, len(walls), refine)
            if n_trials + n_refine > cap:
                raise plan_size_error(
                    "--refine", n_trials + n_refine, f"the grid's {n_trials:,} and up to "
                    f"{n_refine:,} from --refine {refine:g} in gaps up to {gap:g} N s", cap)
        jobs = parse_jobs(args.jobs)
        timeout = parse_timeout(args.timeout)
        connect_s = parse_number(args.connect_timeout, "--connect-timeout")
        if not 0 < connect_s <= 3600:
            raise UsageError(f"--connect-timeout: {connect_s:g} s is not in (0, 3600]")
        base_path = Path(args.base)
        try:
            base = trial_config.load(base_path)  # the only read of the file (its checks)
        except trial_config.ConfigError as e:
            raise UsageError(f"--base: {e}") from None
        check_base(base)
        tasks = plan(base, walls, impulses, push_s, duration, args.point)
        out = Path(args.out) if args.out else ROOT / "sweeps" / f"{base_path.stem}-{stamp}"
        try:
            paths.check_output_dir(out)
        except paths.OutputError as e:
            raise UsageError(str(e)) from None
        existing = [n for n in RESULT_FILES if (out / n).exists()]
        if existing and not args.force:
            raise UsageError(f"--out: {out} already holds results ({', '.join(existing)}): "
                             "choose another --out or pass --force to overwrite them")
        if args.cluster is not None:
            try:
                import distributed  # noqa: F401
            except ImportError:
                raise UsageError("--cluster: Dask distributed is not installed (pip install -r "
                                 "tools/requirements.txt)") from None
            cluster_address(args.cluster)
    except UsageError as e:
        return usage(str(e))

    b = runner.bin_dir()
    if not (b / "wb-sim").exists():
        print(f"sweep: {b / 'wb-sim'} is missing: build first (make) or set WB_BIN",
              file=sys.stderr)
        return 1

    def finish(t: dict) -> dict:
        t = dict(t)
        t["bin"], t["timeout_s"] = str(b), timeout
        return t

    tasks = [finish(t) for t in tasks]
    # wb-sim's own check, then the executor, both before the folder: a wall wb-sim refuses or a
    # cluster that cannot be reached leaves nothing behind.
    try:
        check_walls(tasks)
        pool = (DaskPool(args.cluster, jobs, connect_s) if args.cluster
                else LocalPool(jobs))
    except UsageError as e:
        return usage(str(e))
    except CheckFailed as e:
        print(f"sweep: {e}", file=sys.stderr)
        return 1
    except ValueError as e:  # distributed: an address it cannot parse after all
        return usage(f"--cluster: {args.cluster!r}: {e}")
    except OSError as e:
        print(f"sweep: --cluster: cannot reach {args.cluster}: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("sweep: interrupted before the first trial", file=sys.stderr)
        return 130
    try:
        paths.make_output_dir(out)
    except paths.OutputError as e:
        pool.close(cancel=True)
        return usage(str(e))

    x_star, h = base["trigger"]["x_star_m"], base["trigger"]["com_height_m"]
    say(f"base {base_path}: its pushes replaced by one push ({args.point}) at "
        f"{PUSH_START_S} s for {push_s:g} s (force J / {push_s:g} s)")
    say("eq. 1 with x* = %.3g m, h = %.3g m: %s" % (
        x_star, h, ", ".join(f"L = {L:g} m -> theta_th = {math.atan((L - x_star) / h):.4f} rad"
                            for L in walls)))
    faults = runner.board_kill_args(base) + runner.fault_args(base)
    if faults:
        say(f"every trial with the base's faults: {' '.join(faults)}")

    t0 = time.monotonic()
    results: list[dict] = []
    failed = [0]
    rc = 0
    try:
        say(f"{len(tasks)} trials ({len(walls)} wall(s) x {len(impulses)} impulses x 2 "
            f"strategies) on the {pool.where}, binaries {b}")

        def run_phase(ts, desc):
            prog = Progress(len(ts), args.quiet, desc)

            def on_result(r):
                results.append(r)
                if r.get("error") is not None:
                    failed[0] += 1
                    say(f"trial L = {r['wall_m']:g} J = {r['impulse_Ns']:g} {r['strategy']} "
                        f"FAILED: {r['error']}")
                prog.update(failed[0])
            try:
                pool.run(ts, on_result)
            finally:
                prog.close()

        run_phase(tasks, "sweep")
        if refine is not None:
            extra = refine_tasks(results, tasks, refine, lambda L, J: [
                finish(t) for t in plan(base, [L], [J], push_s, duration, args.point)],
                max_new=cap - len(tasks))
            if extra:
                say(f"refining at {refine:g} N s where survival changes: "
                    f"{len(extra)} more trials")
                run_phase(extra, "refine")
                tasks += extra
    except KeyboardInterrupt:
        print("sweep: interrupted; writing the trials that finished", file=sys.stderr)
        rc = 130
    finally:
        pool.close(cancel=rc == 130)
    wall_s = time.monotonic() - t0

    per_wall = summarize(results, walls)
    write_csv(out / "sweep.csv", results)
    summary = {
        "base": str(base_path), "impulses_Ns": sorted({t["impulse_Ns"] for t in tasks}),
        "push": {"start_s": PUSH_START_S, "duration_s": push_s,
                 "point": args.point, "direction": [1.0, 0.0, 0.0]},
        "duration_s": duration, "faults": base["faults"],
        "x_star_rule": f"x* = {x_star:.6g} m at every L (the base's eq. 1)",
        "executor": pool.where,
        "bin": str(b), "trials": len(results), "failed_trials": failed[0],
        "wall_time_s": round(wall_s, 2), "interrupted": rc == 130,
        "largest_survived_definition": "the largest J such that every J' <= J of the grid "
                                       "survived (did not fall, ran without error)",
        "walls": per_wall,
    }
    (out / "sweep.json").write_text(json.dumps(summary, indent=2) + "\n")
    if results:
        plot(out / "survival.png", results, per_wall, push_s, args.point)
    for e in per_wall.values():
        print(result_line(e))
    say(f"{len(results)} trials in {wall_s:.1f} s wall, {failed[0]} failed -> {out}")
    return exit_status("sweep", rc, failed[0], "sweep.csv")


def exit_status(prog: str, rc: int, failed: int, where: str) -> int:
    """130 interrupted, 1 when some trial failed (said on stderr), else 0."""
    if rc:
        return rc
    if failed:
        print(f"{prog}: {failed} trial(s) FAILED (their errors are in {where})", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
