"""The trial configuration: defaults, expansion, and every class of bad input stopped with a
message naming the field and what is allowed."""
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from trial.config import ConfigError, expand, load, theta_threshold, to_toml  # noqa: E402
import tomllib  # noqa: E402


def test_defaults_expand_and_reproduce_the_paper_threshold():
    cfg = expand({})
    assert cfg["wall"]["distance_m"] == 0.30
    assert cfg["push"] == []
    # eq. 1 with the paper's numbers: theta_th = 0.3672 rad
    assert theta_threshold(cfg) == pytest.approx(0.3672, abs=5e-4)


def test_expanded_config_round_trips_through_toml():
    cfg = expand({"push": [{"force_n": 80.0, "direction": [2, 0, 0]}],
                  "wall": {"incline_mu": 0.1}})
    assert cfg["push"][0]["direction"] == [1.0, 0.0, 0.0]  # normalized
    again = expand(tomllib.loads(to_toml(cfg)))
    assert again == cfg


@pytest.mark.parametrize("raw, message", [
    ({"wall": {"distanse_m": 0.3}}, "wall.distanse_m: unknown key"),
    ({"walls": {}}, "walls: unknown table"),
    ({"wall": {"distance_m": "far"}}, "wall.distance_m: 'far' is not a number; expected a float in [0.05, 2.0]"),
    ({"wall": {"distance_m": 5.0}}, "wall.distance_m: 5.0 is out of range; expected a float in [0.05, 2.0]"),
    ({"trial": {"seed": 1.5}}, "trial.seed: 1.5 is not an integer"),
    ({"trial": {"transport": "usb"}}, "trial.transport: 'usb' is not allowed; expected one of 'auto', 'vcan', 'inproc'"),
    ({"arms": {"enabled": 1}}, "arms.enabled: 1 is not true/false"),
    ({"push": [{}, {"force_n": -3}]}, "push[1].force_n: -3 is out of range"),
    ({"push": [{"direction": [0, 0, 0]}]}, "push[0].direction: [0, 0, 0] has no direction"),
    ({"push": [{"start_s": 9.0}]}, "push[0].start_s: 9.0 is after the end of the trial"),
    ({"stiffness": {"kcd": [[1, 2], [3, 4]]}}, "stiffness.kcd: not symmetric"),
    ({"stiffness": {"kcd": [[1, 0], [0, -4]]}}, "stiffness.kcd: not positive definite"),
    ({"wall": {"friction": math.nan}}, "wall.friction: nan is not finite"),
    ({"push": [{"direction": [math.inf, 0, 0]}]},
     "push[0].direction: [inf, 0, 0] has a component that is not finite"),
    ({"trial": {"stop_after_fall_s": -0.5}},
     "trial.stop_after_fall_s: -0.5 is negative; expected a time >= 0, or -1"),
    ({"trial": {"stop_after_fall_s": -1.5}}, "trial.stop_after_fall_s: -1.5 is out of range"),
    ({"stiffness": {"kcd": [[math.inf, 0], [0, math.inf]]}},
     "stiffness.kcd: [[inf, 0], [0, inf]] has an entry that is not finite"),
    ({"faults": {"frame_loss": 0.6}},
     "faults.frame_loss: 0.6 is out of range; expected a float in [0.0, 0.5]"),
    ({"faults": {"frame_los": 0.1}}, "faults.frame_los: unknown key"),
])
def test_bad_input_names_the_field(raw, message):
    with pytest.raises(ConfigError) as e:
        expand(raw)
    assert message in str(e.value)


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[wall\ndistance_m = 0.3\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load(bad)


def test_a_long_push_direction_is_normalized_not_zero_length():
    # the sum of squares of 1e200 overflows; the direction is still [1, 0, 0]
    cfg = expand({"push": [{"direction": [1e200, 0, 0]}, {"direction": [0, -1e308, 1e308]}]})
    assert cfg["push"][0]["direction"] == [1.0, 0.0, 0.0]
    assert cfg["push"][1]["direction"] == pytest.approx([0, -math.sqrt(0.5), math.sqrt(0.5)])
    assert expand({"trial": {"stop_after_fall_s": -1}})["trial"]["stop_after_fall_s"] == -1.0
    assert expand({"trial": {"stop_after_fall_s": 0}})["trial"]["stop_after_fall_s"] == 0.0


@pytest.mark.parametrize("text", ["", "# only a comment\n", "[trial]\n[wall]\n"])
def test_a_config_that_sets_nothing_is_refused(tmp_path, text):
    p = tmp_path / "empty.toml"
    p.write_text(text)
    with pytest.raises(ConfigError, match="the config sets nothing"):
        load(p)
    p.write_text('[trial]\nname = "x"\n')  # one field is enough: the rest is the default
    assert load(p)["trial"]["duration_s"] == 6.0


def test_walls_turned_and_listed():
    """wall.yaw_deg, [[extra_wall]] and the [[wall]] list form (its first entry the robot's
    wall, the others further walls); the expanded form round-trips through TOML."""
    cfg = expand({"wall": {"yaw_deg": 30.0}})
    assert cfg["wall"]["yaw_deg"] == 30.0 and cfg["extra_wall"] == []
    listed = expand(tomllib.loads(
        "[[wall]]\ndistance_m = 0.35\nyaw_deg = -20.0\nbelief_offset_m = 0.01\n"
        "[[wall]]\ndistance_m = 0.25\nyaw_deg = 90.0\nfriction = 0.5\n"))
    assert listed["wall"]["distance_m"] == 0.35 and listed["wall"]["yaw_deg"] == -20.0
    assert listed["wall"]["belief_offset_m"] == 0.01
    assert listed["extra_wall"] == [{"distance_m": 0.25, "yaw_deg": 90.0, "incline_mu": 0.0,
                                     "friction": 0.5}]
    assert expand(tomllib.loads(to_toml(listed))) == listed
    # the sweep of yaw 0 is the old wall: the default adds nothing to the wb-sim command line
    from trial import runner
    assert "--wall-yaw" not in runner.sim_args(expand({}))
    assert "--wall-yaw" in runner.sim_args(cfg)
    assert runner.sim_args(listed).count("--extra-wall") == 1
    spec = runner.sim_args(listed)[runner.sim_args(listed).index("--extra-wall") + 1]
    assert spec == "distance=0.25,yaw_deg=90.0,incline=0.0,friction=0.5"


@pytest.mark.parametrize("raw, message", [
    ({"wall": {"yaw_deg": 95.0}}, "wall.yaw_deg: 95.0 is out of range; expected a float in [-90.0, 90.0]"),
    ({"extra_wall": [{"yaw_deg": 200.0}]}, "extra_wall[0].yaw_deg: 200.0 is out of range"),
    ({"extra_wall": [{"present": False}]}, "extra_wall[0].present: unknown key"),
    ({"wall": [{}, {"belief_offset_m": 0.1}]}, "wall[1].belief_offset_m: not a key of a further wall"),
    ({"wall": []}, "wall: an empty [[wall]] list"),
    ({"extra_wall": [{}, {}, {}, {}]}, "extra_wall: 4 walls; at most 3 besides [wall]"),
])
def test_bad_walls_are_named(raw, message):
    with pytest.raises(ConfigError) as e:
        expand(raw)
    assert message in str(e.value)
