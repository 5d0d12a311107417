"""Walls at any angle (issue 21, the planar arms): the shipped scenarios tools/scenarios/oblique.toml
(the wall turned 30 deg, a push straight ahead, 30 deg off its normal) and side_wall.toml (a wall
at the robot's left, a lateral push), each judged on the simulation's ground truth against its
control, with the physics admissible to the end:
- oblique: the arms save a push the stabilizer alone does not survive (the polar sweep's cell:
  arms 24 N s, stabilizer only 12 N s, tools/trial/README.md); each arm planned for the wall's line
  in its own sagittal plane (the right's 2 x 0.1558 tan 30 deg = 0.180 m farther), the nearer left
  hand on the wall first; eq. 1 fired on the travel along the wall's normal;
- side wall: eq. 1 fires on the lateral lean toward it, both planar arms stay at rest and say why
  (their planes are parallel to the wall), the upper arm meets the wall and the robot stands; the
  same push without the wall is a sideways fall.
"""
from __future__ import annotations

import json
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from trial_helpers import ROOT, close, needs_build, trial_and_analysis

sys.path.insert(0, str(ROOT))
pytestmark = needs_build
SCENARIOS = ROOT / "tools" / "scenarios"


def variant(tmp: Path, scenario: str, duration: float, arms: bool = True,
            wall: bool = True) -> Path:
    from tools.trial import config

    raw = tomllib.loads((SCENARIOS / f"{scenario}.toml").read_text())
    raw["trial"].update(duration_s=duration, name=f"{scenario}_{'arms' if arms else 'control'}")
    raw.setdefault("arms", {})["enabled"] = arms
    raw["wall"]["present"] = wall
    p = tmp / f"{raw['trial']['name']}{'' if wall else '_nowall'}.toml"
    p.write_text(config.to_toml(config.expand(raw)))
    return p


def run(tmp: Path, cfg: Path):
    from tools.trial import series

    out, s, m = trial_and_analysis(tmp, cfg)
    return s, m, series.load(out / "trial.lcmlog")


def admissible(s: dict, m: dict) -> None:
    # the summary's C++ record and the log's analysis agree on a turned wall too (the pyramid
    # axes at the wall's yaw, the arm links on the wall)
    close(s["physics"], m["physics"], "physics")
    close(s["peak_hand_wall_force_N"], m["peak_hand_wall_force_N"], "peak_hand_wall_force_N")
    for ph in (s["physics"], m["physics"]):
        assert ph["friction_violations"] == 0          # hand forces in the turned wall's pyramid
        assert ph["friction_violation_points_sim"] == 0
        assert ph["drive_envelope_violations"] == 0


def test_oblique_wall_the_arms_save_a_push_the_stabilizer_alone_does_not(tmp_path):
    s, m, tr = run(tmp_path / "arms", variant(tmp_path, "oblique", 2.0))
    c, cm, _ = run(tmp_path / "control", variant(tmp_path, "oblique", 2.0, arms=False))
    assert c["fell"] is True and cm["fell"] is True          # the stabilizer alone falls
    assert s["fell"] is False and m["fell"] is False         # the arms save it, to the end
    admissible(s, m)
    assert s["trigger_time_s"] is not None and s["trigger_time_s"] < 1.0
    # each arm's plan for the wall's line in its own plane: the lines 2 y_s tan(yaw) apart
    first = {}
    for p in tr.plans:
        first.setdefault(p.arm, p)
    assert set(first) == {0, 1}
    assert first[0].rho - first[1].rho == pytest.approx(2 * 0.1558 * math.tan(math.radians(30)),
                                                        abs=1e-6)
    # both hands meet the turned wall, the nearer (left) one first (ground truth)
    f = np.linalg.norm(tr.hand_wall_force, axis=2) > 0
    assert f[:, 0].any() and f[:, 1].any()
    assert tr.t[np.argmax(f[:, 1])] < tr.t[np.argmax(f[:, 0])]
    # the wall pushes back along its own normal (toward the robot: -n_h's side) on each hand
    n_h = np.array([math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0])
    for arm in (0, 1):
        on = np.linalg.norm(tr.hand_wall_force[:, arm], axis=1) > 1e-6  # (1e-18 N: rounding)
        assert (tr.hand_wall_force[on, arm] @ n_h < 0).all()


def test_side_wall_the_planar_arms_stay_down_the_upper_arm_meets_it(tmp_path):
    s, m, tr = run(tmp_path / "wall", variant(tmp_path, "side_wall", 2.0))
    n, nm, _ = run(tmp_path / "nowall", variant(tmp_path, "side_wall", 2.0, wall=False))
    assert n["fell"] is True and "roll" in n["fall_reason"]  # sideways, without the wall
    assert s["fell"] is False and m["fell"] is False
    admissible(s, m)
    # eq. 1 along the side wall's normal: the lateral lean fires it
    assert s["trigger_time_s"] is not None and s["trigger_time_s"] < 0.8
    # the planar arms cannot reach a wall parallel to their planes: no plan, at rest, said why
    assert tr.plans == []
    opt = [e for e in tr.events if e.kind == "optimization"]
    assert len(opt) == 2 and all("parallel" in e.detail for e in opt)
    assert not (np.linalg.norm(tr.hand_wall_force, axis=2) > 0).any()
    # the upper arm (not a hand) meets the wall, pushed back along the wall's normal (-y)
    for ph in (s["physics"], m["physics"]):
        assert len(ph["arm_links_on_wall_s"]) >= 1 and ph["peak_arm_link_wall_force_N"] > 0
    on = np.linalg.norm(tr.arm_wall_force, axis=1) > 1e-6
    assert on.any() and (tr.arm_wall_force[on, 1] < 0).all()
    # the upper body erect in roll once back (the stabilizer's roll loop)
    assert abs(s["final_torso_roll_rad"]) < 0.02
