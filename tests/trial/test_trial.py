"""The trial runner end to end (tools/trial/run.py): a short paper trial in-process reaches the
wall and does not fall (its physics and the control that falls: test_physics.py); the same
trial over vcan (in the QEMU guest where the kernel has no CAN) gives the same summary.json
numbers; the log analysis reproduces summary.json; bad input stops before anything starts; a
component killed mid-trial is named, everything is stopped and the log is kept."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from trial_helpers import (PAPER, ROOT, close, log_analysis, log_states, needs_build, run,
                           short_paper)

pytestmark = needs_build


@pytest.fixture(scope="module")
def inproc_trial(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("inproc")
    out = tmp / "trial"
    r = run([str(short_paper(tmp)), "--out", str(out), "--transport", "inproc", "--no-gif"])
    assert r.returncode == 0, r.stderr
    return out, json.loads((out / "summary.json").read_text()), r


def test_paper_trial_reaches_the_wall_and_does_not_fall(inproc_trial):
    out, s, r = inproc_trial
    assert Path(r.stdout.strip()) == out / "report.md"
    assert s["fell"] is False and s["error"] is None
    th = s["theta_th_rad"]
    assert th == pytest.approx(math.atan(0.15 / 0.39), abs=1e-12)  # eq. 1, the paper's numbers
    assert s["max_lean_rad"] > th
    assert 0.5 < s["trigger_time_s"] < 1.0  # after the push starts, before the chest could touch
    for hand in ("right", "left"):
        assert s["trigger_time_s"] < s["contact_time_s"][hand] < 1.2
        assert s["peak_hand_force_N"][hand] > 1.0  # it leans on the wall
        lo, hi = s["alpha_range"][hand]
        assert 0.3 - 1e-12 <= lo <= hi <= 1.0  # [alpha_min, 1]
    o = s["optimization"]
    assert o["status"] == "ok" and o["feasible"] and not o["fallback"]
    assert o["k_qi"] == pytest.approx([120, 120])  # K_qimax, as in Fig. 4a
    assert s["rejected_frames"] == {"1": 0, "2": 0, "3": 0, "4": 0} and s["decode_errors"] == 0
    assert 0.05 < s["bus_load"]["load"] < 0.6
    for f in ("trial.lcmlog", "config.toml", "report.md", "figures/pitch.png",
              "figures/ellipses.png", "figures/hand_stiffness.png", "figures/alpha_dp.png",
              "figures/filmstrip.png"):
        assert (out / f).stat().st_size > 0, f


COMPARED = ("fell", "fall_reason", "fall_time_s", "duration_s", "max_pelvis_pitch_rad",
            "final_pelvis_pitch_rad", "max_torso_pitch_rad", "final_torso_pitch_rad",
            "max_abs_torso_roll_rad", "final_torso_roll_rad", "max_waist_flexion_rad", "max_waist_extension_rad", "peak_hand_force_N",
            "peak_hand_wall_force_N", "physics", "theta_th_rad", "max_lean_rad",
            "trigger_time_s", "contact_time_s", "final_plan", "alpha_range", "rejected_frames",
            "decode_errors")


def test_analysis_of_the_log_reproduces_summary(inproc_trial):
    out, s, _ = inproc_trial
    env = dict(os.environ, MPLBACKEND="Agg")
    r = subprocess.run([sys.executable, "-m", "tools.trial.analyze", str(out), "--json",
                        "--no-gif", "--out", str(out / "reanalysis")], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    m = json.loads(r.stdout)
    for k in COMPARED:
        close(s[k], m[k], k)
    o = s["optimization"]
    for k in ("method", "norm", "status", "feasible", "fallback", "q", "q_urdf", "k_qi", "k_q",
              "cost", "solve_time_us"):
        close(o[k], m["optimization"][k], f"optimization.{k}")
    assert m["log_integrity"]["gaps"] == {} and m["log_integrity"]["truncated"] is False


@pytest.mark.vcan
def test_vcan_trial_gives_the_same_summary(inproc_trial, tmp_path):
    _, s, _ = inproc_trial
    out = tmp_path / "trial"
    r = run([str(short_paper(tmp_path)), "--out", str(out), "--transport", "vcan",
             "--no-report"], timeout=1800)
    assert r.returncode == 0, r.stderr[-3000:]
    v = json.loads((out / "summary.json").read_text())
    assert v["transport"] == "vcan" and s["transport"] == "inproc"
    for k in COMPARED:
        close(s[k], v[k], k)
    for k in ("q", "q_urdf", "k_qi", "k_q", "cost", "status"):
        close(s["optimization"][k], v["optimization"][k], k)
    # the robot bus as recorded by candump carries exactly the frames the master counted
    assert v["bus_load"]["source"].startswith("candump")
    assert v["bus_load"]["frames"] == s["bus_load"]["frames"]
    assert (out / "candump-robot.log").stat().st_size > 0


# ---- bad input: nothing starts, nothing is overwritten ---------------------------------------

BAD = [
    ("[trial]\nduration_s = 2.0\ncolour = 'red'\n", "trial.colour: unknown key"),
    ("[wall]\ndistance_m = 'far'\n", "wall.distance_m: 'far' is not a number"),
    ("[wall]\ndistance_m = 5.0\n", "wall.distance_m: 5.0 is out of range; expected a float in "
                                   "[0.05, 2.0]"),
    ("[[push]]\nforce_n = -3.0\n", "push[0].force_n: -3.0 is out of range"),
]


@pytest.mark.parametrize("text,message", BAD)
def test_bad_config_names_the_field_and_starts_nothing(tmp_path, text, message):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(text)
    out = tmp_path / "trial"
    r = run([str(cfg), "--out", str(out)])
    assert r.returncode == 2
    assert message in r.stderr
    assert not out.exists()


def test_missing_config_file(tmp_path):
    r = run([str(tmp_path / "nope.toml"), "--out", str(tmp_path / "trial")])
    assert r.returncode == 2 and "nope.toml: no such file" in r.stderr
    assert not (tmp_path / "trial").exists()


def test_existing_trial_folder_is_not_overwritten(tmp_path):
    out = tmp_path / "trial"
    out.mkdir()
    (out / "summary.json").write_text("precious")
    r = run([str(PAPER), "--out", str(out), "--transport", "inproc"])
    assert r.returncode == 2 and "--force" in r.stderr
    assert (out / "summary.json").read_text() == "precious"


# ---- a component dies mid-trial ---------------------------------------------------------------

def test_killed_simulation_is_named_and_its_log_complete(tmp_path):
    """In-process, wb-sim writes the log itself, one flushed event per message: killed with
    SIGKILL mid-trial, it is named, and its log holds every message up to the kill, without
    a sequence gap and without a cut event."""
    out = tmp_path / "trial"
    r = run([str(short_paper(tmp_path, duration=30.0)), "--out", str(out), "--transport",
             "inproc", "--no-report", "--inject-kill", "wb-sim@0.5"])
    assert r.returncode == 1
    assert "wb-sim failed (killed by signal SIGKILL)" in r.stderr
    stopped = dict(json.loads((out / "logs" / "stopped.json").read_text()))
    assert stopped["wb-sim"] == "killed by signal SIGKILL"
    assert "lcm-logger" not in stopped  # in-process: no logger on the LCM network
    assert all(v != "still running" for v in stopped.values()), stopped  # no orphan
    s = json.loads((out / "summary.json").read_text())
    assert "wb-sim" in s["error"]
    a = log_analysis(out)
    assert a["messages"]["WB_STATE"] > 10  # what was logged before the crash is analysable
    assert a["log_integrity"]["gaps"] == {} and a["log_integrity"]["truncated"] is False
    # the state and the planner's status answer every state (1:1, at most one in flight)
    assert abs(a["messages"]["WB_PLANNER"] - a["messages"]["WB_STATE"]) <= 1


@pytest.mark.vcan
def test_killed_board_process_is_named_and_log_kept(tmp_path):
    out = tmp_path / "trial"
    r = run([str(short_paper(tmp_path, duration=30.0)), "--out", str(out), "--transport",
             "vcan", "--no-report", "--inject-kill", "board node 2@2"], timeout=1800)
    assert r.returncode == 1, r.stderr[-2000:]
    assert "board node 2 (armjoint-board) stopped during the trial (killed by signal SIGKILL)" \
        in r.stderr
    inside = json.loads((out / "logs" / "inside.json").read_text())
    stopped = dict(inside["stopped"])
    assert set(stopped) >= {"lcm-logger", "candump", "wb-planner", "wb-sim",
                            *(f"board node {n} (armjoint-board)" for n in (1, 2, 3, 4))}
    assert all(v != "still running" for v in stopped.values()), stopped
    assert log_states(out) > 10
