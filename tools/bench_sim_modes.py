#!/usr/bin/env python3
"""Simulation speed in both bus modes (make bench): simulated seconds per wall second of a 5 s
paper trial (tools/scenarios/paper.toml: pushes, planner in wb-sim) with

  inproc  the four boards in the simulation process (in-process bus), and
  vcan    the four boards as armjoint-board processes over the plant bus (SocketCAN vcan1; the
          planner on vcan0),

both measured inside the same vcan environment (the QEMU guest where the kernel has no CAN), so
that their ratio means something; plus the in-process figure on the host itself. The machines
are noisy: each mode runs --repeat times and the best is reported.

    python3 tools/bench_sim_modes.py --bin build/bench/bin [--duration 5] [--repeat 2]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tools.bench_core import cut_trial  # noqa: E402
from tools.trial import config as trial_config  # noqa: E402
from tools.trial import runner  # noqa: E402


def wb_sim_args(duration: float) -> list[str]:
    cfg = cut_trial(trial_config.load(ROOT / "tools" / "scenarios" / "paper.toml"), duration)
    cfg["trial"]["stop_after_fall_s"] = -1.0
    return runner.sim_args(cfg) + runner.planner_args(cfg) + ["--planner", "internal"]


def one(bin_dir: Path, mode: str, duration: float) -> float:
    args = [str(bin_dir / "wb-sim"), "--transport", mode] + wb_sim_args(duration)
    boards = []
    if mode == "vcan":
        args += ["--bus", "vcan0", "--plant", "vcan1"]
        for n in (1, 2, 3, 4):
            boards.append(subprocess.Popen([str(bin_dir / "armjoint-board"), "--node", str(n),
                                            "--quiet"], stdin=subprocess.DEVNULL))
        time.sleep(1.0)  # the boards bind their sockets before the first sensor frame
    try:
        r = subprocess.run(args, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    finally:
        for b in boards:
            b.terminate()
            b.wait()
    if r.returncode != 0:
        raise SystemExit(f"bench_sim_modes: wb-sim --transport {mode} failed:\n{r.stderr}")
    line = [l for l in r.stdout.splitlines() if l.startswith("{")][-1]
    return json.loads(line)["realtime_factor"]


def best(bin_dir: Path, mode: str, duration: float, repeat: int) -> float:
    return max(one(bin_dir, mode, duration) for _ in range(repeat))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", type=Path, default=ROOT / "build" / "bench" / "bin",
                    help="bin dir of a Release build (default build/bench/bin)")
    ap.add_argument("--duration", type=float, default=5.0, help="simulated seconds (default 5)")
    ap.add_argument("--repeat", type=int, default=2, help="runs per mode, best kept (default 2)")
    ap.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    for exe in ("wb-sim", "armjoint-board"):
        if not (a.bin / exe).exists():
            print(f"bench_sim_modes: {a.bin / exe} missing (build it first)", file=sys.stderr)
            return 1
    if a.inside:
        res = {m: best(a.bin, m, a.duration, a.repeat) for m in ("inproc", "vcan")}
        print("RESULT " + json.dumps(res), flush=True)
        return 0
    host = best(a.bin, "inproc", a.duration, a.repeat)
    print(f"sim speed, {a.duration:g} s paper trial, planner in wb-sim (best of {a.repeat}):")
    print(f"  host, boards in-process:        {host:8.3f} x real time")
    r = subprocess.run([str(ROOT / "tools" / "vcan" / "vcan-run"), "--timeout", "3000", "--",
                        sys.executable, str(Path(__file__).resolve()), "--bin", str(a.bin),
                        "--duration", str(a.duration), "--repeat", str(a.repeat), "--inside"],
                       capture_output=True, text=True, cwd=ROOT)
    lines = [l for l in r.stdout.splitlines() if l.startswith("RESULT ")]
    if r.returncode != 0 or not lines:
        print(f"bench_sim_modes: the guest run failed ({r.returncode}):\n{r.stderr[-2000:]}",
              file=sys.stderr)
        return 1
    g = json.loads(lines[-1].removeprefix("RESULT "))
    where = "guest" if "guest" in r.stderr else "native vcan"
    print(f"  {where}, boards in-process:       {g['inproc']:8.3f} x real time")
    print(f"  {where}, boards as processes:     {g['vcan']:8.3f} x real time  "
          f"(ratio to in-process in the same {where}: {g['vcan'] / g['inproc']:.3f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
