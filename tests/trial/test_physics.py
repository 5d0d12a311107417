"""The physics under the paper trial's outcome (issue: a physically faithful simulated COMAN):
on the paper's first push, in-process, the trial does not fall AND every force and torque the
simulation reports is admissible: every hand-wall force inside the friction pyramid (summary.json
and recomputed from the log), every arm drive torque inside the drive's voltage envelope
(recomputed from the logged drive speed and the drive's parameters), the upper body erect (torso
pitch, waist flexion within 0.2 rad, the waist drive at its bound for at most 2% of the trial),
the contact detected within 20 ms of the first wall force and the hands at their planned posture
once the robot is back (the default reach: the wall as the robot knows it standing, which the
falling robot's hands meet early) or, with the reach planned for the wall where the falling
robot will meet it (reach.wall = "estimated"), the hands meeting it in the planned posture; the
same on a wall of friction 0.3; the stabilizer alone with the same push falls, and a push it
survives does not fire eq. 1. These are invariants of the physics; the
thresholds are the issue's."""
from __future__ import annotations

import os
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("WB_BIN") or
           Path(os.environ.get("WB_HOST_BUILD", ROOT / "build" / "host")) / "bin")
PAPER = ROOT / "tools" / "scenarios" / "paper.toml"
DURATION = 2.5  # the lean on the wall and the way back upright (about 2.0 s); the control
                # without arms touches the wall at about 2.1 s

sys.path.insert(0, str(ROOT))
from tools.trial.metrics import rotation as metrics_rotation  # noqa: E402
from trial_helpers import trial_and_analysis  # noqa: E402

pytestmark = pytest.mark.skipif(not (BIN / "wb-sim").exists(),
                                reason=f"no {BIN}/wb-sim: build the host side first (make)")


def first_push(tmp: Path, name: str, friction: float = 0.8, arms: bool = True,
               force: float | None = None, reach_wall: str | None = None) -> Path:
    raw = tomllib.loads(PAPER.read_text())
    raw["trial"].update(duration_s=DURATION, name=name)
    if reach_wall is not None:
        raw.setdefault("reach", {})["wall"] = reach_wall
    raw["push"] = raw["push"][:1]
    if force is not None:
        raw["push"][0]["force_n"] = force
    raw["wall"]["friction"] = friction
    raw.setdefault("arms", {})["enabled"] = arms
    sys.path.insert(0, str(ROOT))
    from tools.trial import config

    p = tmp / f"{name}.toml"
    p.write_text(config.to_toml(config.expand(raw)))
    return p


def trial(tmp: Path, cfg: Path) -> tuple[Path, dict, dict]:
    """Runs the trial in-process, then the analysis of its log: (folder, summary, analysis)."""
    return trial_and_analysis(tmp, cfg, timeout=900)


@pytest.fixture(scope="module", params=[0.8, 0.3], ids=["mu0.8", "mu0.3"])
def paper_push(request, tmp_path_factory):
    tmp = tmp_path_factory.mktemp(f"mu{request.param}")
    return request.param, *trial(tmp, first_push(tmp, f"paper_mu{request.param}",
                                                 request.param))


def test_does_not_fall(paper_push):
    mu, _, s, m = paper_push
    assert s["fell"] is False and m["fell"] is False
    assert s["physics"]["wall_friction"] == mu


def test_every_hand_wall_force_inside_the_friction_pyramid(paper_push):
    _, _, s, m = paper_push
    for ph in (s["physics"], m["physics"]):  # the run's own count and the log's recount
        assert ph["friction_model"] == "pyramid"
        assert ph["friction_violations"] == 0
        assert ph["friction_violation_points_sim"] == 0
    for hand in ("right", "left"):  # and it did lean on the wall
        assert s["peak_hand_wall_force_N"][hand]["normal"] > 1.0


def test_every_arm_drive_torque_inside_its_envelope(paper_push):
    _, _, s, m = paper_push
    assert s["physics"]["drive_envelope_violations"] == 0
    assert m["physics"]["drive_envelope_violations"] == 0  # from the log's drive speeds


def test_upper_body_erect(paper_push):
    _, _, s, _ = paper_push
    assert s["max_torso_pitch_rad"] < 0.2
    assert s["max_waist_flexion_rad"] < 0.2  # the trunk does not fold forward
    assert s["physics"]["drive_saturation"].get("WaistLat", 0.0) <= 0.02
    assert s["max_pelvis_pitch_rad"] < 0.7


def test_contact_on_time_and_the_hands_at_their_plan_once_back(paper_push):
    """The standing reach: the falling robot's hands meet the wall before the planned posture
    (measured 0.21 m from it), the arms' compliance takes the difference, and once the robot is
    back on its feet each arm holds its plan: the hand within 2 cm of the plan's point (its own
    weight's sag at k_q = 60 Nm/rad, about 5 mm, and the stance's few mm)."""
    from tools.trial import series

    _, out, s, m = paper_push
    tr = series.load(out / "trial.lcmlog")
    names = list(tr.point_names)
    for arm, hand in enumerate(("right", "left")):
        r = m["reach"][hand]
        assert r["first_force_s"] is not None and r["detected_s"] is not None
        assert abs(r["detection_delay_s"]) <= 0.020  # within 20 ms of the first wall force
        assert r["plans"] == 1 and s["final_plan"][hand]["plans"] == 1  # planned once
        p = [p for p in tr.plans if p.arm == arm][0]
        assert p.rho == pytest.approx(0.30, abs=1e-12)  # the wall as known standing: rho = L
        # at the end (the robot back on its feet) the hand where the plan put it
        rot = metrics_rotation(tr.trunk_quat[-1])
        sh = tr.points[-1, names.index(f"{hand[0]}_shoulder")]
        planned = sh + p.hand[0] * rot[:, 0] + p.hand[1] * rot[:, 2]
        d = tr.hand_pos[-1, arm] - planned
        d -= d.dot(rot[:, 1]) * rot[:, 1]
        assert np.linalg.norm(d) <= 0.02, (hand, d)


@pytest.fixture(scope="module")
def estimated_reach(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("estimated")
    return trial(tmp, first_push(tmp, "paper_estimated", reach_wall="estimated"))


def test_reach_for_the_estimated_wall_meets_it_in_the_planned_posture(estimated_reach):
    """reach.wall = "estimated": eq. 19 for the wall where the falling robot will meet it,
    predicted at the hand's arrival and re-planned: the hand meets the wall in that posture."""
    _, s, m = estimated_reach
    assert s["fell"] is False
    assert s["physics"]["friction_violations"] == 0
    assert s["physics"]["drive_envelope_violations"] == 0
    for hand in ("right", "left"):
        r = m["reach"][hand]
        assert abs(r["detection_delay_s"]) <= 0.020
        assert r["hand_miss_m"] <= 0.03  # within 3 cm of the eq. 19 contact point
        assert r["joint_miss_rad"] <= 0.1
        assert r["plans"] >= 1 and s["final_plan"][hand]["plans"] >= r["plans"]


def test_eq1_does_not_fire_on_a_push_the_stabilizer_survives(tmp_path):
    """The other side of the threshold: 60 N for 0.2 s (12 Ns), which the stabilizer alone
    survives, leaves the lean below theta_th: the arms never move (no false trigger)."""
    _, s, _ = trial(tmp_path, first_push(tmp_path, "survivable", arms=True, force=60.0))
    assert s["fell"] is False
    assert s["trigger_time_s"] is None and s["optimization"] is None
    assert 0 < s["max_lean_rad"] < s["theta_th_rad"]


def test_stabilizer_alone_with_the_same_push_falls(tmp_path):
    _, s, m = trial(tmp_path, first_push(tmp_path, "control", arms=False))
    assert s["fell"] is True and s["fall_reason"] == "trunk touches the wall"
    assert s["physics"]["friction_violations"] == 0
    assert s["trigger_time_s"] is not None  # eq. 1 saw the fall coming ...
    assert s["optimization"] is None  # ... but the arms stayed down
