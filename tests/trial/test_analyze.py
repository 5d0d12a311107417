"""The trial analysis (tools/trial: logread, metrics, figures, report, analyze) on synthetic LCM
logs written with lcm.EventLog: a scripted trial whose every metric is known in closed form,
then the same log with sequence gaps, truncated inside an event, and with garbage in the middle;
and the behaviour of lcm.EventLog itself on damaged logs, which the reader is built around.
"""
import json
import math
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import lcm
import pytest

ROOT = Path(__file__).resolve().parents[2]

from tools.trial import analyze, lcmtypes, metrics, series  # noqa: E402
from tools.trial.config import expand, theta_threshold, to_toml  # noqa: E402
from tools.trial.logread import read_log  # noqa: E402

RATE = 500.0
DURATION = 2.0
T_PUSH, T_PUSH_END = 0.5, 0.7
T_TRIGGER = 0.9
T_CONTACT = {0: 1.1, 1: 1.15}
ALPHA_END = {0: 0.42, 1: 0.61}  # alpha falls linearly from 1 at contact to this at the end
PEAK_PITCH, T_PEAK, PITCH_SETTLE = 0.42, 1.0, 0.30
FORCE = {0: (-50.0, 0.0, 20.0), 1: (-40.0, 0.0, 30.0)}  # norms 53.85, 50
SPIKE_T, SPIKE = 1.3, (-90.0, 0.0, 0.0)  # right hand: 90 N peak at one state
REJECTED, DECODE_ERRORS = [0, 1, 0, 2], 3
FALL_T, FALL_REASON = 1.8, "trunk pitch 1.10 rad > 1.0 rad"
FALL_SIM_T = 1.799  # the simulation's 1 ms step the fall latched, between two 2 ms states
NAMES = ["r_sole", "r_ankle", "r_knee", "r_hip", "r_shoulder", "r_elbow", "r_wrist",
         "l_sole", "l_ankle", "l_knee", "l_hip", "l_shoulder", "l_elbow", "l_wrist",
         "waist", "torso"]
UPRIGHT = {"sole": (0.03, 0.0), "ankle": (0.0, 0.06), "knee": (0.0, 0.28), "hip": (0.0, 0.50),
           "shoulder": (0.0, 0.78), "waist": (0.0, 0.52), "torso": (0.0, 0.65)}
PLAN = dict(method="default", norm="frobenius", status="ok", feasible=True, fallback=False,
            q=[0.61, -0.87], q_urdf=[-0.61, -0.87], k_qi=[64.2, 118.9], k_q=[41.9, 59.7],
            cost=0.8125, solve_time_us=57.0)
# The physics block, scripted: the torso leans half as far as the pelvis; one state with the
# right hand's wall force outside the pyramid (20 N up on 10 N normal, mu 0.8); the simulation's
# own per-point count 2 at one state; the arm drives at the gear's 50 Nm from the trigger for
# 0.1 s (saturated, inside the envelope), one state at 60 Nm at rest (outside it); the waist
# drive at its 50 Nm bound for 0.1 s; the feet carry 139 N with one 500 N spike.
TORSO = 0.5
VIOL_T, SIM_VIOL_T, OVER_T, FOOT_SPIKE_T = 1.22, 1.25, 1.45, 1.64
REDO = (1.5, 1.6)  # one friction redo per state (the damaged-log tests lose none of these)
DRIVE_SAT = (T_TRIGGER, T_TRIGGER + 0.1)
WAIST_SAT = (1.2, 1.3)
SIM_TEXT = """model_path = "coman.urdf"
step = 0.001
[wall]
enabled = true
distance = 0.3
incline = 0.0
friction = 0.8
[contact]
floor_friction = 0.8
[sea]
gear_ratio = 100.0
torque_constant = 0.041
winding_resistance = 0.664
voltage_max = 40.0
current_max = 50.0
gear_torque_limit = 50.0
"""


def in_window(t, w):
    return w[0] - 1e-9 <= t < w[1] - 1e-9


def pitch_at(t):
    """0, then a rise to PEAK_PITCH at T_PEAK, then settling towards PITCH_SETTLE."""
    if t < T_PUSH:
        return 0.0
    if t <= T_PEAK:
        return PEAK_PITCH * math.sin(0.5 * math.pi * (t - T_PUSH) / (T_PEAK - T_PUSH)) ** 2
    return PITCH_SETTLE + (PEAK_PITCH - PITCH_SETTLE) * math.exp(-(t - T_PEAK) / 0.1)


def stick(t, p):
    """Stick-figure points leaning by pitch p about the ankle, arms reaching after the trigger."""
    c, s = math.cos(p), math.sin(p)
    rot = lambda x, z: (x * c + z * s, -x * s + z * c)  # noqa: E731
    a = 0.0 if t < T_TRIGGER else min(1.4, 4.0 * (t - T_TRIGGER))
    pts = []
    for n in NAMES:
        side, _, part = n.partition("_") if "_" in n else ("", "", n)
        y = {"r": -0.1, "l": 0.1}.get(side, 0.0)
        if part in ("elbow", "wrist"):  # hanging with the lean, swinging forward by a
            sx, sz = rot(*UPRIGHT["shoulder"])
            r = 0.18 if part == "elbow" else 0.38
            x, z = sx + r * math.sin(a + p), sz - r * math.cos(a + p)
        else:
            x, z = rot(*UPRIGHT[part])
        pts.append([x, y, z])
    return pts


@dataclass
class Synth:
    """A written synthetic log and what was written into it."""
    path: Path
    offsets: list = field(default_factory=list)  # (byte offset, channel, seq) of every event
    states: list = field(default_factory=list)   # (t, pitch) of every WB_STATE written


def write_log(path, wb, fall=False, drop_state=(), damaged_state_seq=None):
    """The scripted trial: states at 500 Hz, planner status every state, events, plans, alpha."""
    cfg = expand({"trial": {"duration_s": DURATION},
                  "push": [{"start_s": T_PUSH, "duration_s": T_PUSH_END - T_PUSH}]})
    log = lcm.EventLog(str(path), "w", overwrite=True)
    syn = Synth(Path(path))
    seq = {}

    def put(ch, msg, t):
        msg.seq = seq.get(ch, 0)
        seq[ch] = msg.seq + 1
        if ch == "WB_STATE" and damaged_state_seq and msg.seq == damaged_state_seq[0]:
            msg.seq = damaged_state_seq[1]  # a damaged seq field; the count goes on
        msg.utime = round(t * 1e6)
        syn.offsets.append((log.tell(), ch, msg.seq))
        log.write_event(1_700_000_000_000_000 + msg.utime, ch, msg.encode())

    c = wb.trial_config_t()
    c.config_text = to_toml(cfg) + series.SIM_MARKER + SIM_TEXT
    c.wall_distance, c.wall_incline = 0.30, 0.0
    c.duration, c.step, c.num_pushes = DURATION, 0.001, 1
    put("WB_CONFIG", c, 0.0)
    n = int(DURATION * RATE) + 1
    contact_sent = set()
    for i in range(n):
        t = i / RATE
        p = pitch_at(t)
        if abs(t - T_PUSH) < 1e-9 or abs(t - T_PUSH_END) < 1e-9:
            e = wb.push_event_t()
            e.index, e.started, e.force, e.duration, e.point = 0, t < 0.6, [60.0, 0, 0], 0.2, \
                "both_shoulders"
            put("WB_PUSH", e, t)
        s = wb.robot_state_t()
        s.pelvis_pitch = p
        s.torso_pitch = TORSO * p
        s.num_points, s.point_names, s.points = len(NAMES), NAMES, stick(t, p)
        s.num_joints, s.joint_names = 2, ["WaistLat", "RHipSag"]
        s.q, s.qd, s.joint_effort = [-0.5 * p, -0.45], [0.0, 0.0], [50.0, 50.0]
        s.tau = [50.0 if in_window(t, WAIST_SAT) else 10.0, 20.0]
        for arm in (0, 1):
            if t >= T_CONTACT[arm]:
                s.hand_force[arm] = list(FORCE[arm])
        if abs(t - SPIKE_T) < 1e-9:
            s.hand_force[0] = list(SPIKE)
        s.hand_wall_force = [list(f) for f in s.hand_force]
        if abs(t - VIOL_T) < 1e-9:
            s.hand_wall_force[0] = [-10.0, 0.0, 20.0]
        s.friction_violations = 2 if abs(t - SIM_VIOL_T) < 1e-9 else 0
        s.friction_redos = 1 if in_window(t, REDO) else 0
        fz = 500.0 if abs(t - FOOT_SPIKE_T) < 1e-9 else 139.0
        s.foot_force = [[0.0, 0.0, fz], [0.0, 0.0, 139.0]]
        for k in range(4):
            if in_window(t, DRIVE_SAT):
                s.motor_torque[k], s.drive_saturation[k] = 50.0, 4
        if abs(t - OVER_T) < 1e-9:
            s.motor_torque[1] = 60.0
        s.fallen = fall and t >= FALL_T - 1e-9
        if i in drop_state:
            seq["WB_STATE"] = seq.get("WB_STATE", 0) + 1  # published but lost
        else:
            put("WB_STATE", s, t)
        syn.states.append((t, p))
        if fall and abs(t - FALL_T) < 1e-9:
            f = wb.planner_event_t()
            f.kind, f.arm, f.detail, f.value = "fall", -1, FALL_REASON, FALL_SIM_T  # as wb-sim
            put("WB_SIM_EVENT", f, t)
        if abs(t - T_TRIGGER) < 1e-9:
            e = wb.planner_event_t()
            e.kind, e.arm, e.value, e.detail = "trigger", -1, p, f"pitch {p:.3f}"
            put("WB_EVENT", e, t)
            for arm in (0, 1):
                pl = wb.arm_plan_t()
                pl.arm, pl.rho, pl.mu = arm, 0.30, 0.0
                pl.k_cd = [[2000.0, 0.0], [0.0, 10000.0]]
                pl.k_c = [[1500.0, 900.0], [900.0, 4000.0]]
                pl.hand, pl.elbow = [0.30, -0.1], [0.05, -0.17]
                pl.k_qf, pl.k_qi_max, pl.link_lengths = [120.0] * 2, [120.0] * 2, [0.18, 0.2]
                for k, v in PLAN.items():
                    setattr(pl, k, v)
                put("WB_PLAN", pl, t)
                o = wb.planner_event_t()
                o.kind, o.arm, o.detail = "optimization", arm, "ok"
                put("WB_EVENT", o, t)
        for arm in (0, 1):
            if t >= T_CONTACT[arm] - 1e-9 and arm not in contact_sent:
                contact_sent.add(arm)
                e = wb.planner_event_t()
                e.kind, e.arm, e.value = "contact", arm, t
                put("WB_EVENT", e, t)
        st = wb.planner_status_t()
        st.state_seq, st.triggered, st.lean = i, t >= T_TRIGGER, p
        st.theta_th = theta_threshold(cfg)
        late = t >= 1.5
        st.board_rejected = REJECTED if late else [0, 0, 0, 0]
        st.decode_errors = DECODE_ERRORS if late else 0
        put("WB_PLANNER", st, t)
        if t >= T_TRIGGER - 1e-9:
            for arm in (0, 1):
                a = wb.alpha_t()
                a.arm = arm
                a.in_contact = t >= T_CONTACT[arm] - 1e-9
                if a.in_contact:
                    frac = (t - T_CONTACT[arm]) / (DURATION - T_CONTACT[arm])
                    a.alpha = 1.0 + frac * (ALPHA_END[arm] - 1.0)
                    a.dp = [-0.05 * frac, 0.01 * frac]
                else:
                    a.alpha = 1.0
                a.k_q = [60.0 * a.alpha, 60.0 * a.alpha]
                a.hand = [0.3 + a.dp[0], -0.1 + a.dp[1]]
                a.contact_point = [0.3, -0.1]
                put("WB_ALPHA", a, t)
    log.close()
    return syn


@pytest.fixture(scope="module")
def wb(lcm_types):
    return lcmtypes.load()


@pytest.fixture(scope="module")
def good(tmp_path_factory, wb):
    return write_log(tmp_path_factory.mktemp("good") / "trial.lcmlog", wb)


def counts_of(syn, upto=None):
    out = {}
    for off, ch, _ in syn.offsets:
        if upto is None or off < upto:
            out[ch] = out.get(ch, 0) + 1
    return out


def check_intact_metrics(m, syn):
    """Every metric of the scripted trial against the value it was written with."""
    assert m["fell"] is False and m["fall_time_s"] is None and m["fall_reason"] is None
    assert m["theta_th_rad"] == pytest.approx(math.atan((0.30 - 0.15) / 0.39), abs=1e-12)
    assert m["trigger_time_s"] == pytest.approx(T_TRIGGER, abs=1e-9)
    assert m["contact_time_s"] == pytest.approx({"right": T_CONTACT[0], "left": T_CONTACT[1]},
                                                abs=1e-9)
    assert m["max_pelvis_pitch_rad"] == pytest.approx(PEAK_PITCH, abs=1e-12)
    assert m["final_pelvis_pitch_rad"] == pytest.approx(pitch_at(DURATION), abs=1e-12)
    assert m["max_torso_pitch_rad"] == pytest.approx(TORSO * PEAK_PITCH, abs=1e-12)
    assert m["final_torso_pitch_rad"] == pytest.approx(TORSO * pitch_at(DURATION), abs=1e-12)
    assert m["max_waist_flexion_rad"] == 0.0  # it only extends: q = -pitch / 2
    assert m["max_waist_extension_rad"] == pytest.approx(0.5 * PEAK_PITCH, abs=1e-12)
    assert m["max_lean_rad"] == pytest.approx(PEAK_PITCH, abs=1e-12)
    assert m["peak_hand_force_N"]["right"] == pytest.approx(90.0, abs=1e-9)
    assert m["peak_hand_force_N"]["left"] == pytest.approx(50.0, abs=1e-9)
    # the wall's part, split on the wall (vertical: normal -x, tangential y and z)
    assert m["peak_hand_wall_force_N"]["right"] == pytest.approx(
        {"normal": 90.0, "tangential": 20.0}, abs=1e-9)
    assert m["peak_hand_wall_force_N"]["left"] == pytest.approx(
        {"normal": 40.0, "tangential": 30.0}, abs=1e-9)
    ph = m["physics"]
    assert ph["friction_model"] == "pyramid" and ph["wall_friction"] == 0.8
    assert ph["friction_violations"] == 1  # the one scripted state, not the inside ones
    assert ph["friction_violation_points_sim"] == 2
    n_states = m["messages"]["WB_STATE"]
    assert ph["friction_redos"] == sum(1 for t, _ in syn.states if in_window(t, REDO))
    assert ph["drive_envelope_violations"] == 1  # 60 Nm at rest, the gear rates 50
    n_drive = sum(1 for t, _ in syn.states if in_window(t, DRIVE_SAT))
    n_waist = sum(1 for t, _ in syn.states if in_window(t, WAIST_SAT))
    want = {name: pytest.approx(n_drive / n_states, abs=1e-12)
            for name in ("RShSag", "RElbj", "LShSag", "LElbj")}
    want["WaistLat"] = pytest.approx(n_waist / n_states, abs=1e-12)
    assert ph["drive_saturation"] == want
    assert ph["peak_foot_force_N"] == {"right": 500.0, "left": 139.0}
    assert m["final_plan"]["right"]["plans"] == 1
    assert m["final_plan"]["right"]["q_urdf"] == PLAN["q_urdf"]
    opt = m["optimization"]
    assert {k: opt[k] for k in PLAN} == PLAN  # doubles go through LCM losslessly
    for arm, name in ((0, "right"), (1, "left")):
        assert m["alpha_range"][name] == pytest.approx([ALPHA_END[arm], 1.0], abs=1e-12)
    assert m["rejected_frames"] == {"1": 0, "2": 1, "3": 0, "4": 2}
    assert m["decode_errors"] == DECODE_ERRORS
    assert m["duration_s"] == pytest.approx(DURATION, abs=1e-9)


def test_intact_log_every_metric(good):
    tr = series.load(good.path)
    m = metrics.compute(tr)
    assert tuple(m) == metrics.KEYS
    check_intact_metrics(m, good)
    assert m["messages"] == {**{ch: 0 for ch in m["messages"]}, **counts_of(good)}
    assert m["messages"]["WB_STATE"] == 1001 and m["messages"]["WB_SIM_EVENT"] == 0
    assert m["log_integrity"] == {"gaps": {}, "truncated": False, "corrupt_bytes_skipped": 0,
                                  "message": "intact"}
    # The wall line is anchored at the shoulders of the first state (upright: x 0, z 0.78).
    assert tr.wall["x_sh0"] == pytest.approx(0.0, abs=1e-12)
    assert tr.wall["z_sh0"] == pytest.approx(0.78, abs=1e-12)
    assert tr.wall_x([0.0, 1.0]) == pytest.approx([0.30, 0.30])


def test_theta_th_from_config_when_planner_absent(good, tmp_path):
    tr = series.load(good.path)
    tr.statuses = []
    th, src = metrics.theta_th(tr)
    assert th == pytest.approx(0.3672, abs=5e-4) and src.startswith("config")


def test_config_of_a_bare_wb_sim_is_understood():
    """wb-sim without the runner logs its own config description ([wall] enabled/distance)."""
    cfg, err, dflt = series.parse_config("step = 0.001\n[wall]\nenabled = false\n"
                                         "distance = 0.4\nincline = 0.1\n")
    assert err is None
    assert cfg["wall"] == {"distance_m": 0.4, "incline_mu": 0.1, "friction": 0.8,
                          "present": False, "belief_offset_m": 0.0, "yaw_deg": 0.0}
    assert "trigger.x_star_m" in dflt and "wall.distance_m" not in dflt
    # the description's yaw is in radians, the schema's in degrees
    turned, _, dflt = series.parse_config("[wall]\ndistance = 0.3\nyaw = 0.5235987755982988\n")
    assert turned["wall"]["yaw_deg"] == pytest.approx(30.0, abs=1e-12)
    assert "wall.yaw_deg" not in dflt
    assert series.parse_config("not = toml = at all")[0] is None


def test_fall_metrics(tmp_path, wb):
    syn = write_log(tmp_path / "fall.lcmlog", wb, fall=True)
    m = metrics.compute(series.load(syn.path))
    assert m["fell"] is True
    # the simulation's fall time (summary.json's), not the first fallen state's 1.8
    assert m["fall_time_s"] == FALL_SIM_T
    assert m["fall_reason"] == FALL_REASON


def test_sequence_gap_reported_exactly(tmp_path, wb):
    syn = write_log(tmp_path / "gap.lcmlog", wb, drop_state=(10, 11, 12))
    m = metrics.compute(series.load(syn.path))
    li = m["log_integrity"]
    assert li["gaps"] == {"WB_STATE": [[9, 3]]}
    assert not li["truncated"] and li["corrupt_bytes_skipped"] == 0
    assert "WB_STATE: 3 messages missing (3 after seq 9)" in li["message"]
    assert m["messages"]["WB_STATE"] == 998
    check_intact_metrics(m, syn)  # the gap is early and changes no metric


@pytest.mark.parametrize("bad", [13_257_468, 7])
def test_one_damaged_seq_is_a_discontinuity_not_a_gap(tmp_path, wb, bad):
    """One WB_STATE seq damaged (seq 101 reads 13257468, or 7): the message is there and the
    next one continues the count, so nothing is missing and nothing is out of order."""
    syn = write_log(tmp_path / "seq.lcmlog", wb, damaged_state_seq=(101, bad))
    m = metrics.compute(series.load(syn.path))
    li = m["log_integrity"]
    assert li["gaps"] == {}
    assert m["messages"]["WB_STATE"] == 1001  # every state read
    assert (f"WB_STATE: 1 sequence discontinuity (seq {bad} after 100; the next message "
            "continues the count: a damaged seq, no message missing)") in li["message"]
    assert "missing (" not in li["message"] and "not above" not in li["message"]
    d = metrics.details(series.load(syn.path))
    assert d["seq_discontinuities"] == {"WB_STATE": [[100, bad]]}
    assert d["seq_not_increasing"] == {}


def test_gap_rules_on_seq_lists():
    from tools.trial.logread import LogRead, _find_gaps

    def find(seqs):
        lr = LogRead(Path("x"), 0, seqs={"C": seqs})
        _find_gaps(lr)
        return lr.gaps.get("C"), lr.discontinuities.get("C"), lr.disorder.get("C")

    assert find([0, 1, 2, 3]) == (None, None, None)
    assert find([0, 1, 5, 6]) == ([[1, 3]], None, None)  # lost messages: a gap
    assert find([0, 1, 99, 2, 3]) == (None, [[1, 99]], None)  # an extra, damaged seq
    assert find([0, 1, 99, 3, 4]) == (None, [[1, 99]], None)  # seq 2 damaged
    assert find([0, 1, 2, 0, 4]) == (None, [[2, 0]], None)  # damaged backwards
    assert find([0, 1, 9000, 9001]) == ([[1, 8998]], None, None)  # the count went on: a gap
    assert find([0, 1, 2, 2, 3]) == (None, None, 1)  # a duplicate


def _cut_inside(syn, seq):
    """Offset of the WB_STATE with this seq and of the event after it."""
    i = next(k for k, (_, ch, s) in enumerate(syn.offsets) if ch == "WB_STATE" and s == seq)
    return syn.offsets[i][0], syn.offsets[i + 1][0]


def test_truncated_log_reported_and_intact_part_analysed(good, tmp_path):
    start, end = _cut_inside(good, 600)
    cut = (start + end) // 2
    p = tmp_path / "trunc.lcmlog"
    p.write_bytes(good.path.read_bytes()[:cut])
    tr = series.load(p)
    m = metrics.compute(tr)
    li = m["log_integrity"]
    assert li["truncated"] is True and li["corrupt_bytes_skipped"] == 0 and li["gaps"] == {}
    assert tr.log.truncated_at == start and tr.log.truncated_missing == end - cut
    assert f"at byte {start}" in li["message"]
    # The intact part: states 0..599 (the last one at 599 / 500 s), everything logged before.
    assert m["messages"]["WB_STATE"] == 600
    assert m["messages"] == {**{ch: 0 for ch in m["messages"]}, **counts_of(good, start)}
    assert m["duration_s"] == pytest.approx(599 / RATE, abs=1e-9)
    assert m["final_pelvis_pitch_rad"] == pytest.approx(pitch_at(599 / RATE), abs=1e-12)
    assert m["max_pelvis_pitch_rad"] == pytest.approx(PEAK_PITCH, abs=1e-12)
    assert m["contact_time_s"]["left"] == pytest.approx(T_CONTACT[1], abs=1e-9)
    assert m["rejected_frames"] == {"1": 0, "2": 0, "3": 0, "4": 0}  # 1.5 s not reached
    # Truncated inside the 28-byte header, too.
    p.write_bytes(good.path.read_bytes()[:start + 10])
    lr = read_log(p)
    assert lr.truncated and lr.truncated_at == start and lr.counts["WB_STATE"] == 600


GARBAGE = b"not an lcm event! " * 3  # 54 bytes, no sync word in it


def _corrupted(good, tmp_path):
    """Garbage inserted after WB_STATE 400 and written over the header of WB_STATE 700."""
    data = bytearray(good.path.read_bytes())
    _, after400 = _cut_inside(good, 400)
    s700, e700 = _cut_inside(good, 700)
    data[s700:s700 + 20] = b"\x00" * 20  # sync word and header gone
    data[after400:after400] = GARBAGE
    p = tmp_path / "corrupt.lcmlog"
    p.write_bytes(bytes(data))
    return p, e700 - s700


def test_lcm_eventlog_behaviour_on_damage(good, tmp_path):
    """What logread is built around (lcm 1.5.3): iteration stops silently at the first damage
    (and drops the intact event before garbage), reading on after a None resynchronizes."""
    p, _ = _corrupted(good, tmp_path)
    n_iter = sum(1 for _ in lcm.EventLog(str(p)))
    i400 = next(k for k, (_, ch, s) in enumerate(good.offsets) if ch == "WB_STATE" and s == 400)
    assert n_iter == i400  # state 400 itself is discarded: garbage follows it
    log = lcm.EventLog(str(p))
    n, nones = 0, 0
    while True:
        e = log.read_next_event()
        if e is None:
            nones += 1
            if log.tell() >= log.size():
                break
            continue
        n += 1
    assert nones == 3  # at state 400, at state 699 (its successor is damaged), at the end
    assert n == len(good.offsets) - 3  # 400, 699 discarded, 700 destroyed
    # Truncated: the partial last event gives None, like the end of the file.
    start, end = _cut_inside(good, 600)
    t = tmp_path / "t.lcmlog"
    t.write_bytes(good.path.read_bytes()[:(start + end) // 2])
    assert sum(1 for _ in lcm.EventLog(str(t))) == next(
        k for k, (o, _, _) in enumerate(good.offsets) if o == start)


def test_corrupt_log_resynced_and_rest_analysed(good, tmp_path):
    p, len700 = _corrupted(good, tmp_path)
    tr = series.load(p)
    m = metrics.compute(tr)
    li = m["log_integrity"]
    assert li["truncated"] is False
    assert li["corrupt_bytes_skipped"] == len(GARBAGE) + len700
    assert li["gaps"] == {"WB_STATE": [[699, 1]]}
    assert tr.log.salvaged == 2  # states 400 and 699, which lcm's reader threw away
    assert [(r.size) for r in tr.log.regions] == [len(GARBAGE), len700]
    assert "corrupt: " in li["message"] and "WB_STATE: 1 messages missing" in li["message"]
    assert m["messages"]["WB_STATE"] == 1000
    check_intact_metrics(m, good)  # everything after the damage was analysed


def test_undecodable_payload_counted(good, tmp_path):
    data = bytearray(good.path.read_bytes())
    s, e = _cut_inside(good, 300)
    data[s + 28 + len("WB_STATE")] ^= 0xFF  # first byte of the type fingerprint
    p = tmp_path / "fp.lcmlog"
    p.write_bytes(bytes(data))
    lr = read_log(p)
    assert lr.undecodable == {"WB_STATE": 1}
    assert lr.gaps == {"WB_STATE": [[299, 1]]}
    assert lr.corrupt_bytes_skipped == e - s


def test_cli_writes_report_and_figures(good, tmp_path, capsys):
    out = tmp_path / "out"
    assert analyze.main([str(good.path.parent), "--out", str(out), "--no-gif"]) == 0
    cap = capsys.readouterr()
    assert cap.out.strip() == str(out / "report.md")
    assert "analyze: reading" in cap.err
    for name in ("pitch", "ellipses", "hand_stiffness", "alpha_dp", "filmstrip"):
        data = (out / "figures" / f"{name}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, name
    rep = (out / "report.md").read_text()
    assert "figures/filmstrip.png" in rep and "Intact" in rep and "Not drawn" not in rep
    assert not (out / "trial.gif").exists()
    saved = json.loads((out / "analysis.json").read_text())
    check_intact_metrics(saved["metrics"], good)


def test_cli_gif_has_frames(good, tmp_path):
    from PIL import Image
    out = tmp_path / "gif"
    assert analyze.main([str(good.path), "--out", str(out)]) == 0
    with Image.open(out / "trial.gif") as im:
        assert im.n_frames > 1


def test_cli_damaged_log_warns_and_exits_0(good, tmp_path, capsys):
    p, _ = _corrupted(good, tmp_path)
    assert analyze.main([str(p), "--no-gif", "--json"]) == 0
    cap = capsys.readouterr()
    m = json.loads(cap.out)
    assert m["log_integrity"]["corrupt_bytes_skipped"] > 0
    assert "WARNING" in cap.err and str(p) in cap.err
    assert "WARNING: the log is not intact" in (tmp_path / "report.md").read_text()


def _run(*args):
    return subprocess.run([sys.executable, "-m", "tools.trial.analyze", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120, env=os.environ.copy())


def test_cli_exit_codes_and_json(good, tmp_path):
    r = _run(str(tmp_path / "nope.lcmlog"))
    assert r.returncode == 1 and "nope.lcmlog" in r.stderr
    r = _run(str(tmp_path))  # a folder without trial.lcmlog
    assert r.returncode == 1 and "trial.lcmlog" in r.stderr
    empty = tmp_path / "empty.lcmlog"
    empty.write_bytes(b"")
    r = _run(str(empty))
    assert r.returncode == 1 and "empty.lcmlog" in r.stderr and "empty" in r.stderr
    junk = tmp_path / "junk.lcmlog"
    junk.write_bytes(GARBAGE * 10)
    r = _run(str(junk))
    assert r.returncode == 1 and "no WB_STATE" in r.stderr
    r = _run(str(good.path), "--bogus")
    assert r.returncode == 2 and "--bogus" in r.stderr
    r = _run()
    assert r.returncode == 2
    r = _run("--help")
    assert r.returncode == 0 and "TRIAL_DIR_OR_LOG" in r.stdout and "Exit status" in r.stdout
    r = _run(str(good.path), "--out", str(tmp_path / "j"), "--no-gif", "--json")
    assert r.returncode == 0, r.stderr
    m = json.loads(r.stdout)
    assert tuple(m) == metrics.KEYS + ("reach",)  # and how the hands met the wall
    assert set(m["reach"]) == {"right", "left"}
    check_intact_metrics(m, good)
    assert str(tmp_path / "j" / "report.md") in r.stderr


@pytest.mark.parametrize("kind", ["file", "under_file", "proc"])
def test_cli_unusable_out_is_a_usage_error(good, tmp_path, kind):
    """--out naming a file, a folder under a file, or a pseudo file system: exit 2 with the
    folder named, no traceback, the file untouched."""
    f = tmp_path / "a_file"
    f.write_text("precious")
    out = {"file": f, "under_file": f / "sub", "proc": Path("/proc/wb-analyze-test")}[kind]
    r = _run(str(good.path), "--out", str(out), "--no-gif")
    assert r.returncode == 2, r.stderr
    assert f"--out {out}" in r.stderr and "Traceback" not in r.stderr
    assert f.read_text() == "precious" and sorted(os.listdir(tmp_path)) == ["a_file"]
    assert out == f or not out.exists()


# ---- hostile input (review of 2026-12-20) ---------------------------------------------------

def test_huge_data_length_is_damage_not_a_crash(good, tmp_path):
    """lcm's reader trusts an event's data length: 0x7fffffff crashed the analysis (SIGSEGV).
    Such an event is now skipped as damage and the rest analysed."""
    import struct
    data = bytearray(good.path.read_bytes())
    s, e = _cut_inside(good, 500)
    struct.pack_into(">I", data, s + 24, 0x7FFFFFFF)  # the data length field of state 500
    p = tmp_path / "dl.lcmlog"
    p.write_bytes(bytes(data))
    r = _run(str(p), "--out", str(tmp_path / "o"), "--no-gif", "--json")
    assert r.returncode == 0, r.stderr
    m = json.loads(r.stdout)
    assert m["log_integrity"]["gaps"] == {"WB_STATE": [[499, 1]]}
    assert m["log_integrity"]["corrupt_bytes_skipped"] == e - s  # that event, nothing more


def test_a_fifo_is_not_a_log(tmp_path):
    f = tmp_path / "trial.lcmlog"
    os.mkfifo(f)
    r = _run(str(f), "--out", str(tmp_path / "o"))
    assert r.returncode == 1 and "not a regular file" in r.stderr


def test_reanalysis_keeps_how_the_trial_ran(good, tmp_path):
    """The report's last part comes from the trial's summary.json (faults, master events):
    analysing the folder again writes it again, instead of dropping it."""
    import shutil
    t = tmp_path / "trial"
    shutil.copytree(good.path.parent, t)
    (t / "summary.json").write_text(json.dumps({
        "scenario": "x", "transport": "inproc", "error": None,
        "faults": {"board_kill": {"node": 1, "off_s": 0.95, "on_s": 1.45, "how": "test"}},
        "master_events": ["node 1 lost (no heartbeat)"]}))
    for _ in range(2):
        r = _run(str(t), "--no-gif", "--quiet")
        assert r.returncode == 0, r.stderr
        rep = (t / "report.md").read_text()
        assert rep.count("## Run (summary.json)") == 1
        assert "| CAN master event | node 1 lost (no heartbeat) |" in rep
        assert "fault: board 1 lost power | at t = 0.95 s" in rep
    assert r.stderr == ""  # --quiet: no progress


def test_out_into_another_trial_needs_force(good, tmp_path):
    other = tmp_path / "other"
    other.mkdir()
    (other / "summary.json").write_text("{}")
    (other / "report.md").write_text("theirs")
    r = _run(str(good.path), "--out", str(other), "--no-gif")
    assert r.returncode == 2 and "holds another trial" in r.stderr
    assert (other / "report.md").read_text() == "theirs"
    r = _run(str(good.path), "--out", str(other), "--no-gif", "--force")
    assert r.returncode == 0, r.stderr
