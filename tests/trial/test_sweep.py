"""The push-survival sweep (tools/trial/sweep.py): a two-impulse grid at L = 0.3 m on the local
process pool and on a Dask LocalCluster (identical results: the simulation is deterministic),
and the bad-input exit codes (checked before anything runs).

Runs wb-sim from WB_BIN (default build/host/bin); a Release build keeps this under a minute.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tools.trial import runner, sweep

ROOT = Path(__file__).resolve().parents[2]
WB_SIM = runner.bin_dir() / "wb-sim"
needs_sim = pytest.mark.skipif(not WB_SIM.exists(),
                               reason=f"{WB_SIM} is missing (build the host side or set WB_BIN)")

# 2 N s: both strategies stay up; 14 N s (the paper's push, 70 N for 0.2 s): the arms hold it,
# the stabilizer alone falls onto the wall.
GRID = "2,14"
SAME_KEYS = ("wall_m", "x_star_m", "impulse_Ns", "force_N", "arms", "fell", "fall_reason",
             "fall_time_s", "max_torso_pitch_rad", "max_pelvis_pitch_rad", "max_lean_rad",
             "trigger_time_s", "contact_right_s",
             "contact_left_s", "error")


def cli(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "tools.trial.sweep", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "WB_BIN": str(runner.bin_dir())})


def check_small_grid(out: Path, r) -> list[dict]:
    assert r.returncode == 0, r.stderr
    rows = sweep.read_csv(out / "sweep.csv")
    assert [(x["impulse_Ns"], x["arms"]) for x in rows] == [
        (2.0, True), (2.0, False), (14.0, True), (14.0, False)]
    assert all(x["wall_m"] == 0.3 and x["x_star_m"] == 0.15 and x["error"] is None
               for x in rows)
    assert [x["force_N"] for x in rows] == [10.0, 10.0, 70.0, 70.0]
    fell = {(x["impulse_Ns"], x["arms"]): x["fell"] for x in rows}
    assert fell == {(2.0, True): False, (2.0, False): False,
                    (14.0, True): False, (14.0, False): True}
    arms14 = rows[2]
    assert arms14["trigger_time_s"] is not None and arms14["contact_right_s"] is not None
    assert rows[3]["fall_time_s"] is not None and rows[3]["contact_right_s"] is None
    assert rows[1]["trigger_time_s"] is None  # 2 N s: eq. 1 does not fire
    s = json.loads((out / "sweep.json").read_text())
    w = s["walls"]["0.3"]
    assert w["arms"]["largest_survived_Ns"] == 14.0
    assert w["stabilizer_only"]["largest_survived_Ns"] == 2.0
    assert w["stabilizer_only"]["max_survived_Ns"] == 2.0
    assert w["ratio"] == pytest.approx(7.0)
    assert w["trigger"]["counts"] == {"false_triggers": 0, "missed_falls": 0, "saved": 1,
                                      "too_late": 0}
    assert s["failed_trials"] == 0
    png = out / "survival.png"
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "L = 0.3 m" in r.stdout and "ratio 7.00" in r.stdout
    return rows


@needs_sim
def test_pool_and_dask_local_cluster_agree(tmp_path):
    a, b = tmp_path / "pool", tmp_path / "dask"
    ra = cli("--impulses", GRID, "--walls", "0.3", "--jobs", "2", "--out", str(a), "--quiet")
    rows_a = check_small_grid(a, ra)
    pytest.importorskip("distributed", reason="Dask distributed is not installed")
    rb = cli("--impulses", GRID, "--walls", "0.3", "--jobs", "2", "--cluster", "local",
             "--out", str(b), "--quiet")
    rows_b = check_small_grid(b, rb)
    assert [{k: x[k] for k in SAME_KEYS} for x in rows_a] == \
           [{k: x[k] for k in SAME_KEYS} for x in rows_b]
    assert "LocalCluster" in json.loads((b / "sweep.json").read_text())["executor"]
    # results are not overwritten without --force
    rc = cli("--impulses", GRID, "--out", str(a), "--quiet")
    assert rc.returncode == 2 and "--out" in rc.stderr and "--force" in rc.stderr


def test_failed_trial_is_recorded_and_counted(tmp_path):
    # a wb-sim that exits non-zero: a fake bin folder whose wb-sim is a failing script
    fake = tmp_path / "bin"
    fake.mkdir()
    # (it accepts the command line: --check, asked once per wall before anything runs, is 0)
    (fake / "wb-sim").write_text('#!/bin/sh\nfor a; do [ "$a" = --check ] && exit 0; done\n'
                                 "echo 'wb-sim: boom' >&2\nexit 3\n")
    (fake / "wb-sim").chmod(0o755)
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-m", "tools.trial.sweep", "--impulses", "2",
                        "--out", str(out), "--quiet", "--jobs", "1"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120,
                       env={**os.environ, "WB_BIN": str(fake)})
    assert r.returncode == 1, r.stderr
    rows = sweep.read_csv(out / "sweep.csv")
    assert len(rows) == 2 and all("exit status 3" in x["error"] and "boom" in x["error"]
                                  for x in rows)
    s = json.loads((out / "sweep.json").read_text())
    assert s["failed_trials"] == 2
    assert s["walls"]["0.3"]["arms"]["largest_survived_Ns"] is None


@pytest.mark.parametrize("args, option", [
    (["--impulses", ""], "--impulses"),
    (["--impulses", "10:4:2"], "--impulses"),          # empty range
    (["--impulses", "-2,4"], "--impulses"),            # negative
    (["--impulses", "4:40:0"], "--impulses"),          # step
    (["--impulses", "abc"], "--impulses"),
    (["--impulses", "500"], "--impulses"),             # 2500 N > push.force_n range
    (["--walls", "0.01"], "--walls"),                  # below wall.distance_m range
    (["--walls", "0.3,3.0"], "--walls"),               # above it
    (["--walls", "x"], "--walls"),
    (["--push-duration", "0"], "--push-duration"),
    (["--duration", "0.2"], "--duration"),
    (["--jobs", "0"], "--jobs"),
    (["--base", "/nonexistent.toml"], "--base"),
])
def test_bad_input_exits_2_naming_the_option(tmp_path, args, option):
    out = tmp_path / "o"
    r = cli(*args, "--out", str(out), "--quiet", timeout=60)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert option in r.stderr, r.stderr
    assert not out.exists()  # nothing ran, nothing written


def test_grid_parsing():
    assert sweep.parse_grid("4:10:2") == [4, 6, 8, 10]
    assert sweep.parse_grid("2:6:2, 5, 4") == [2, 4, 5, 6]
    assert sweep.parse_grid("0.5:1.5:0.5") == [0.5, 1.0, 1.5]
    with pytest.raises(sweep.UsageError, match="empty"):
        sweep.parse_grid(" , ")


def test_largest_survived_is_the_unbroken_run():
    def r(j, arms, fell, error=None):
        return {"wall_m": 0.3, "x_star_m": 0.15, "impulse_Ns": j, "arms": arms,
                "strategy": "arms" if arms else "stabilizer_only", "fell": fell, "error": error}
    res = [r(2, True, False), r(4, True, True), r(6, True, False), r(8, True, True),
           r(2, False, False), r(4, False, None, error="wb-sim exit status 1"),
           r(6, False, False)]
    e = sweep.summarize(res, [0.3])["0.3"]
    assert e["arms"]["largest_survived_Ns"] == 2 and e["arms"]["max_survived_Ns"] == 6
    assert e["stabilizer_only"]["largest_survived_Ns"] == 2
    assert e["stabilizer_only"]["failed"] == 1
    assert e["ratio"] == 1.0


def test_trigger_accuracy_counts():
    """Eq. 1 judged on the control: fired on a survived push = false trigger; no fire before a
    fall = missed fall; the arms at the same push decide saved or too late."""
    def r(j, arms, fell, trig=None, fall_t=None):
        return {"wall_m": 0.3, "x_star_m": 0.15, "impulse_Ns": j, "arms": arms,
                "strategy": "arms" if arms else "stabilizer_only", "fell": fell, "error": None,
                "trigger_time_s": trig, "fall_time_s": fall_t}
    res = [r(10, False, False), r(12, False, False, trig=0.9),     # survived, fired: false
           r(14, False, True, trig=0.8, fall_t=2.0), r(14, True, False, trig=0.8),  # saved
           r(16, False, True, trig=0.7, fall_t=1.1), r(16, True, True, trig=0.7),   # too late
           r(18, False, True, trig=None, fall_t=1.0), r(18, True, True),            # missed
           r(20, False, True, trig=1.2, fall_t=1.0), r(20, True, True, trig=1.2)]   # missed
    t = sweep.summarize(res, [0.3])["0.3"]["trigger"]
    assert t["false_triggers"] == [12] and t["missed_falls"] == [18, 20]
    assert t["saved"] == [14] and t["too_late"] == [16, 18, 20]
    assert t["counts"] == {"false_triggers": 1, "missed_falls": 2, "saved": 1, "too_late": 3}
