"""The paper's second half (Sec. IV, Fig. 6-8 frames 7-16): the robot on the wall with compliant
arms, pushed again, does not collapse; alpha regulates; contact ends and comes back.

Trials in-process, each judged on the simulation's ground truth (the wall's force on each hand,
the trunk's contacts) against what the planner decided from its own measurements:
- the paper trial as shipped (tools/scenarios/paper.toml): the robot pushed into the wall, back
  off it, then pushed on both shoulders and on one shoulder while it stands with its hands at
  the wall: every stretch of wall force on a hand is one planner contact, touched within 20 ms
  of the first force and left within 20 ms of the last, no contact without force; the hands on
  the wall through the second and third pushes; alpha strictly between its bounds for part of
  each contact; the physics admissible to the end;
- a push of 40 N for 0.3 s while both hands are on the wall (the first contact), on both
  shoulders and on one: the trunk never touches the wall, no hand force leaves its friction
  pyramid, no drive torque its envelope;
- Fig. 7's map (tools/trial/alpha_map.py, numpy) equals the planner's eq. 22 (C++) at every
  displacement the trial measured in contact.
"""
from __future__ import annotations

import json
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from trial_helpers import PAPER, ROOT, needs_build, trial_and_analysis

sys.path.insert(0, str(ROOT))
pytestmark = needs_build

HANDS = ("right", "left")


def scenario(tmp: Path, name: str, pushes: list[dict] | None = None,
             duration: float | None = None) -> Path:
    from tools.trial import config

    raw = tomllib.loads(PAPER.read_text())
    raw["trial"]["name"] = name
    if duration is not None:
        raw["trial"]["duration_s"] = duration
    if pushes is not None:
        raw["push"] = pushes
    p = tmp / f"{name}.toml"
    p.write_text(config.to_toml(config.expand(raw)))
    return p


def trial(tmp: Path, cfg: Path):
    """Runs the trial in-process and analyses its log: (summary, analysis, details, Trial)."""
    from tools.trial import series

    out, s, m = trial_and_analysis(tmp, cfg)
    d = json.loads((out / "analysis" / "analysis.json").read_text())["details"]
    return s, m, d, series.load(out / "trial.lcmlog")


def admissible(s: dict, m: dict) -> None:
    for ph in (s["physics"], m["physics"]):
        assert ph["friction_violations"] == 0
        assert ph["friction_violation_points_sim"] == 0
        assert ph["drive_envelope_violations"] == 0


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("paper")
    return trial(tmp, PAPER)


def test_paper_trial_stands_with_admissible_physics_to_the_end(paper):
    s, m, _, tr = paper
    assert s["fell"] is False and m["fell"] is False
    assert s["duration_s"] == pytest.approx(4.0)
    admissible(s, m)
    assert s["max_torso_pitch_rad"] < 0.2  # the upper body erect throughout


def test_every_stretch_of_wall_force_is_one_contact_touched_and_left_within_20_ms(paper):
    s, m, d, _ = paper
    assert m["contacts_s"] == s["contacts_s"]  # the log says what the run counted
    for hand in HANDS:
        ct = d["contact_truth"][hand]
        assert ct["false_contacts"] == 0, ct
        # a touch shorter than the 10 ms a loss needs to be told from a dip may be missed
        assert all(b - a < 0.02 for a, b in ct["missed_force_spans_s"]), ct
        rows = ct["contacts"]
        assert len(rows) >= 3, rows  # the reach, the second push, the third push
        for r in rows:
            assert -0.020 <= r["touch_delay_s"] <= 0.020, r
            if r["lost_s"] is not None:
                assert -0.020 <= r["loss_delay_s"] <= 0.020, r  # within 20 ms of the last force
        # the first contact ends (the robot is back on its feet), the later ones come back
        assert rows[0]["lost_s"] is not None and rows[1]["detected_s"] > rows[0]["lost_s"]


def test_hands_on_the_wall_through_the_second_and_third_pushes(paper):
    s, _, _, tr = paper
    cfg = tomllib.loads(PAPER.read_text())
    for push in cfg["push"][1:]:
        a, b = push["start_s"], push["start_s"] + push["duration_s"]
        sel = (tr.t >= a) & (tr.t <= b)
        on = np.linalg.norm(tr.hand_wall_force[sel], axis=2) > 0
        for arm, hand in enumerate(HANDS):
            # the push brings a hand standing at the wall onto it at once, and it stays there
            assert on[:, arm].mean() >= 0.6, (push, hand, on[:, arm].mean())
            planner = [c for c in s["contacts_s"][hand] if c[0] <= b and (c[1] or 9) >= a]
            assert planner, (push, hand)


def test_alpha_regulates_between_its_bounds_in_every_contact(paper):
    s, _, _, tr = paper
    lo = tomllib.loads(PAPER.read_text())["alpha"]["min"]
    for arm, hand in enumerate(HANDS):
        f = s["alpha_in_contact"][hand]
        assert f["cycles"] > 100
        assert f["between"] >= 0.3, f  # measured 0.70
        a = tr.alpha[arm]
        for ep in range(1, int(a.episode.max()) + 1):
            sel = a.in_contact & (a.episode == ep)
            x = a.alpha[sel]
            assert ((x > lo + 1e-6) & (x < 1 - 1e-6)).any(), (hand, ep)
            assert (x >= lo - 1e-12).all() and (x <= 1 + 1e-12).all()
        # out of contact the plan's own stiffness: alpha 1
        assert np.all(a.alpha[~a.in_contact] == 1.0)


def test_fig7_map_is_eq22_at_the_measured_displacements(paper):
    from tools.trial.alpha_map import alpha_field

    _, _, _, tr = paper
    lo = tomllib.loads(PAPER.read_text())["alpha"]["min"]
    for arm in (0, 1):
        a = tr.alpha[arm]
        c = a.in_contact
        p = [p for p in tr.plans if p.arm == arm][-1]  # standing reach: one plan per arm
        field, raw = alpha_field(p.k_c, p.k_cd, a.dp[c, 0], a.dp[c, 1], lo)
        assert np.abs(field - a.alpha[c]).max() < 1e-9
        assert np.abs(raw - a.alpha_eq22[c]).max() < 1e-9 * (1 + np.abs(raw).max())


@pytest.fixture(scope="module", params=["both_shoulders", "right_shoulder"])
def pushed_on_the_wall(request, tmp_path_factory):
    """The paper's first push, then 40 N for 0.3 s from 1.0 s, while both hands are on the wall
    (from 0.89 s, measured)."""
    tmp = tmp_path_factory.mktemp(request.param)
    cfg = tomllib.loads(PAPER.read_text())
    pushes = [cfg["push"][0], {"start_s": 1.0, "duration_s": 0.3, "force_n": 40.0,
                               "point": request.param}]
    return request.param, trial(tmp, scenario(tmp, f"lean_{request.param}", pushes, 2.5))


def test_a_push_on_the_leaning_robot_is_held(pushed_on_the_wall):
    point, (s, m, _, tr) = pushed_on_the_wall
    i = int(np.searchsorted(tr.t, 1.0))
    on = np.linalg.norm(tr.hand_wall_force[i], axis=1) > 0
    assert on.all(), f"{point}: the hands are not both on the wall when the push starts"
    assert s["fell"] is False, s["fall_reason"]  # the trunk never touches the wall
    admissible(s, m)  # no hand force outside its pyramid, no drive torque outside its envelope
    assert s["max_torso_pitch_rad"] < 0.2
