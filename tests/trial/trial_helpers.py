"""What the trial tests share: the trial runner as a user runs it (`python -m tools.trial.run`),
the paper scenario cut to its first push with [faults] and [trial] keys, the log analysis as
JSON, and a recursive comparison of summaries."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("WB_BIN") or
           Path(os.environ.get("WB_HOST_BUILD", ROOT / "build" / "host")) / "bin")
PAPER = ROOT / "tools" / "scenarios" / "paper.toml"

needs_build = pytest.mark.skipif(not (BIN / "wb-sim").exists(),
                                 reason=f"no {BIN}/wb-sim: build the host side first (make)")


def run(args: list[str], timeout: float = 1200) -> subprocess.CompletedProcess:
    env = dict(os.environ, WB_BIN=str(BIN), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "tools.trial.run"] + args, cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)




def short_paper(tmp: Path, arms: bool = True, duration: float = 1.2,
                faults: dict | None = None, trial: dict | None = None) -> Path:
    """The paper scenario cut to its first push (the one that makes it reach the wall), with
    a [faults] table and [trial] keys when given."""
    raw = tomllib.loads(PAPER.read_text())
    raw["trial"].update(duration_s=duration, name="paper_short" if arms else "control_short")
    raw["trial"].update(trial or {})
    raw["push"] = raw["push"][:1]
    raw.setdefault("arms", {})["enabled"] = arms
    if faults:
        raw["faults"] = faults
    sys.path.insert(0, str(ROOT))
    from tools.trial import config

    p = tmp / ("paper_short.toml" if arms else "control_short.toml")
    p.write_text(config.to_toml(config.expand(raw)))
    return p




def close(a, b, path=""):
    """Recursive equality, floats within 1e-9 relative (the log stores doubles exactly; the
    analysis recomputes norms and maxima the same way)."""
    if isinstance(a, dict):
        assert set(a) == set(b), path
        for k in a:
            close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert b == pytest.approx(a, rel=1e-9, abs=1e-12), path
    else:
        assert a == b, path




def trial_and_analysis(tmp: Path, cfg: Path, timeout: float = 1200) -> tuple[Path, dict, dict]:
    """Runs the trial in-process (no report), then the analysis of its log: (folder, summary,
    analysis); the analysis's details are in folder/analysis/analysis.json."""
    out = tmp / "trial"
    env = dict(os.environ, WB_BIN=str(BIN), MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "tools.trial.run", str(cfg), "--out", str(out),
                        "--transport", "inproc", "--no-report"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    r = subprocess.run([sys.executable, "-m", "tools.trial.analyze", str(out), "--json",
                        "--no-gif", "--out", str(out / "analysis")], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    return out, s, json.loads(r.stdout)


def log_analysis(out: Path) -> dict:
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "tools.trial.analyze", str(out), "--json",
                        "--no-gif", "--out", str(out / "reanalysis")], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)




def log_states(out: Path) -> int:
    return log_analysis(out)["messages"]["WB_STATE"]



def timed(cmd: list[str], timeout: float = 300) -> tuple[subprocess.CompletedProcess, float, float]:
    """(result, CPU seconds, wall seconds) of a command run from the repository: CPU time is
    what a loaded machine cannot inflate (on an idle one it is the wall time)."""
    import resource
    import time

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout)
    wall = time.monotonic() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return r, cpu, wall
