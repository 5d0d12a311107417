"""The omnidirectional sweep (tools/trial/polar_sweep.py): the push's direction off the wall's
normal and the wall's yaw, the outputs, the trial it runs for a case against sweep.py's own,
and bad input refused before anything runs.

Runs wb-sim from WB_BIN (default build/host/bin); a Release build keeps this under a minute.
"""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tools.trial import config as trial_config
from tools.trial import polar_sweep, runner, sweep

ROOT = Path(__file__).resolve().parents[2]
WB_SIM = runner.bin_dir() / "wb-sim"
needs_sim = pytest.mark.skipif(not WB_SIM.exists(),
                               reason=f"{WB_SIM} is missing (build the host side or set WB_BIN)")


def cli(*args, timeout=600):
    return subprocess.run([sys.executable, "-m", "tools.trial.polar_sweep", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "WB_BIN": str(runner.bin_dir())})


def test_push_direction_is_off_the_wall_normal():
    assert sweep.push_direction(0, 0) == [1.0, 0.0, 0.0]  # exactly the paper's
    assert sweep.push_direction(0, 90) == pytest.approx([0, 1, 0], abs=1e-15)
    assert sweep.push_direction(30, -30) == pytest.approx([1, 0, 0], abs=1e-15)
    c, s = math.cos(math.radians(60)), math.sin(math.radians(60))
    assert sweep.push_direction(30, 30) == pytest.approx([c, s, 0], abs=1e-15)


def test_plan_turns_the_wall_and_the_push():
    """Every task's wb-sim command line carries the wall's yaw and the push's direction."""
    base = trial_config.load(sweep.DEFAULT_BASE)
    tasks = polar_sweep.plan(base, 0.3, [-30.0, 0.0], [0.0, 60.0], [10.0], 0.2, 3.0,
                             "both_shoulders")
    assert len(tasks) == 2 * 2 * 1 * 2
    for t in tasks:
        a = t["args"]
        push = a[a.index("--push") + 1].split(",")
        d = [float(x) for x in push[3:6]]
        assert d == pytest.approx(sweep.push_direction(t["wall_yaw_deg"], t["off_normal_deg"]),
                                  abs=1e-12)
        assert float(push[2]) == pytest.approx(50.0)  # 10 N s over 0.2 s
        if t["wall_yaw_deg"] == 0:
            assert "--wall-yaw" not in a  # yaw 0: the paper's wall, the old command line
        else:
            assert a[a.index("--wall-yaw") + 1] == repr(t["wall_yaw_deg"])


@needs_sim
def test_yaw_zero_square_push_is_the_sweeps_trial(tmp_path):
    """The case (yaw 0, 0 deg) is sweep.py's trial: the same outcome at the paper's push (14 N s:
    the arms hold it, the stabilizer alone falls onto the wall), and a push along the wall does
    not fire eq. 1, which looks along the wall's normal."""
    out = tmp_path / "p"
    r = cli("--wall-yaws", "0", "--directions", "0,90", "--impulses", "2,14", "--out", str(out),
            "--quiet")
    assert r.returncode == 0, r.stderr
    with open(out / "polar.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1 * 2 * 2 * 2
    by = {(float(x["off_normal_deg"]), float(x["impulse_Ns"]), x["arms"] == "1"): x for x in rows}
    assert by[(0.0, 14.0, True)]["fell"] == "0" and by[(0.0, 14.0, False)]["fell"] == "1"
    assert by[(0.0, 14.0, True)]["trigger_time_s"] != ""
    # 14 N s fires eq. 1 square to the wall; along it (90 deg) the robot falls sideways (pelvis
    # roll) and eq. 1, looking along the wall's normal, does not fire, nor does a hand touch
    for arms in (True, False):
        assert by[(0.0, 14.0, arms)]["trigger_time_s"] != ""
        assert by[(90.0, 14.0, arms)]["trigger_time_s"] == ""
        assert by[(90.0, 14.0, arms)]["contact_right_s"] == ""
    s = json.loads((out / "polar.json").read_text())
    case = next(c for c in s["cases"] if c["off_normal_deg"] == 0.0)
    assert case["arms"]["largest_survived_Ns"] == 14.0
    assert case["stabilizer_only"]["largest_survived_Ns"] == 2.0
    assert case["ratio"] == pytest.approx(7.0)
    md = (out / "polar.md").read_text()
    assert "| +0 | +0 | 14 | 2 | 7.00 |" in md
    assert (out / "polar.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "push +0 deg off its normal" in r.stdout


@pytest.mark.parametrize("args, option", [
    (["--wall-yaws", "100"], "--wall-yaws"),
    (["--wall-yaws", ""], "--wall-yaws"),
    (["--directions", "181"], "--directions"),
    (["--directions", "x"], "--directions"),
    (["--wall", "0.01"], "wall.distance_m"),
    (["--impulses", "-2"], "--impulses"),
    (["--jobs", "0"], "--jobs"),
])
def test_bad_input_exits_2_naming_the_option(tmp_path, args, option):
    out = tmp_path / "o"
    r = cli(*args, "--out", str(out), "--quiet", timeout=60)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert option in r.stderr, r.stderr
    assert not out.exists()
