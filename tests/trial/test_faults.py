"""Fault injection in trials ([faults] in the trial config, tools/trial/config.py): robot-bus
frame loss (in-process), the planner process killed, the plant stalled (vcan, in the QEMU guest
where the kernel has no CAN), and a joint board losing power and getting it back (in-process: a
fresh board; vcan: its process SIGKILLed and restarted). For each: the boards reach SAFE within
the documented time, the runner names the fault, the log stays complete, and the report lists
the fault and its effects."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from trial_helpers import log_analysis, needs_build, run, short_paper

pytestmark = needs_build


def test_frame_loss_fault_is_injected_counted_and_reported(tmp_path):
    """[faults] frame_loss = 0.05: the master's end of the robot bus loses 5% of the frames each
    way; the summary counts them (lost / frames within the binomial spread of p), the report
    names the fault, the log stays complete, the boards reject nothing that arrived (the rolling
    counter accepts up to two lost frames in a row), no board goes missing, and the arms still
    reach the wall with the contact detected within 20 ms of the first hand force."""
    cfg = short_paper(tmp_path, faults={"frame_loss": 0.05, "frame_loss_seed": 3})
    out = tmp_path / "trial"
    r = run([str(cfg), "--out", str(out), "--transport", "inproc", "--no-gif"])
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    loss = s["faults"]["frame_loss"]
    assert loss["p"] == 0.05 and loss["seed"] == 3
    for way in ("to_boards", "to_master"):
        n, lost = loss[way]["frames"], loss[way]["lost"]
        assert n > 500  # a 1.2 s trial: ~660 setpoint frames out, ~1,900 telemetry frames in
        assert abs(lost / n - 0.05) <= 4 * math.sqrt(0.05 * 0.95 / n), (way, lost, n)
    assert "fault: robot-bus frame loss | p = 0.05" in (out / "report.md").read_text()
    assert s["fell"] is False
    assert not any("missing" in e for e in s["master_events"]), s["master_events"]
    a = log_analysis(out)
    assert a["log_integrity"]["gaps"] == {}
    for arm in ("right", "left"):
        reach = a["reach"][arm]
        assert reach["first_force_s"] is not None
        assert 0 <= reach["detection_delay_s"] <= 0.020, reach




@pytest.mark.vcan
def test_planner_killed_boards_reach_safe_on_their_watchdog(tmp_path):
    """[faults] planner_kill_s = 0.6 over vcan: the planner process dies (SIGKILL) at the first
    state at or after 0.6 s; the runner names the fault and the simulation runs on without it;
    every board, receiving no setpoint, enters SAFE by its watchdog 100 ticks (0.1 s) after the
    last setpoint it had, which the planner sent at most one setpoint period (10 ms) before it
    died; the summary and the report list the fault."""
    cfg = short_paper(tmp_path, faults={"planner_kill_s": 0.6})
    out = tmp_path / "trial"
    r = run([str(cfg), "--out", str(out), "--transport", "vcan"], timeout=1800)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "fault injection: wb-planner died (killed by signal SIGKILL)" in r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["faults"]["planner_kill"] == {"at_s": 0.6, "died": True}
    assert "fault: planner killed | at t = 0.6 s" in (out / "report.md").read_text()
    a = log_analysis(out)
    print("board SAFE [s]:", a["board_safe_s"])
    for node, t in a["board_safe_s"].items():
        assert t is not None, (node, a["board_safe_s"])
        assert 0.6 + 0.1 - 0.012 <= t <= 0.6 + 0.1 + 0.004, (node, t)




@pytest.mark.vcan
def test_plant_stall_boards_reach_safe_on_their_backstop(tmp_path):
    """[faults] plant_stall_s = 0.6 over vcan: the simulation stops ticking for 8 s of wall time
    with the boards' backstop at 5 s (trial.board_stall_ms: above the slowest tick measured in
    the guest, 2.7 s; a 0.5 s backstop tripped on an ordinary slow tick before the stall, under
    load in CI); each board enters SAFE on it and says why; when the plant goes on, every board reports SAFE from the first tick after the
    stall (sim time 0.6 s, nothing moved in between); the summary and the report list it."""
    cfg = short_paper(tmp_path, faults={"plant_stall_s": 0.6, "plant_stall_for_s": 8.0},
                      trial={"board_stall_ms": 5000})
    out = tmp_path / "trial"
    r = run([str(cfg), "--out", str(out), "--transport", "vcan"], timeout=1800)
    assert r.returncode == 0, r.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    stall = s["faults"]["plant_stall"]
    assert (stall["at_s"], stall["for_s"], stall["board_stall_ms"]) == (0.6, 8.0, 5000)
    said = stall["boards_said"]  # each board's backstop, ENABLED -> SAFE, once, on the stall
    assert len(said) == 4 and all("after tick 600;" in l for l in said), said
    assert sorted(l.split(":")[0] for l in said) == [f"armjoint-board node {n}" for n in (1, 2, 3, 4)]
    assert "fault: plant stalled | at t = 0.6 s" in (out / "report.md").read_text()
    a = log_analysis(out)
    print("board SAFE [s]:", a["board_safe_s"])
    for node, t in a["board_safe_s"].items():
        assert t is not None and 0.6 <= t <= 0.6 + 0.004, (node, t)




def test_planner_kill_is_refused_in_process(tmp_path):
    cfg = short_paper(tmp_path, faults={"planner_kill_s": 0.6})
    out = tmp_path / "trial"
    r = run([str(cfg), "--out", str(out), "--transport", "inproc"])
    assert r.returncode == 2
    assert "faults.planner_kill_s needs --transport vcan" in r.stderr
    assert not out.exists()


# ---- a joint board loses power and gets it back ------------------------------------------

BOARD_KILL = {"board_kill_node": 1, "board_kill_s": 0.95, "board_restart_s": 1.45}
HB_PERIOD, HB_TIMEOUT, WATCHDOG = 0.1, 0.35, 0.1  # firmware/app/README.md, can_master.hpp


def _board_kill_trial(tmp_path, transport: str):
    cfg = short_paper(tmp_path, duration=1.8, faults=BOARD_KILL)
    out = tmp_path / "trial"
    r = run([str(cfg), "--out", str(out), "--transport", transport, "--no-gif"], timeout=1800)
    assert r.returncode == 0, r.stderr[-3000:]
    return out, json.loads((out / "summary.json").read_text()), r


def _check_board_kill(out, s):
    """What a power cycle of node 1 (the right shoulder) at 0.95 s (the hands on the wall since
    0.92 s) and back at 1.45 s must do, whatever the transport."""
    bk = s["faults"]["board_kill"]
    assert (bk["node"], bk["off_s"], bk["on_s"]) == (1, 0.95, 1.45)
    report = (out / "report.md").read_text()
    assert "fault: board 1 lost power | at t = 0.95 s, powered again at t = 1.45 s" in report
    ev = s["master_events"]
    order = [ev.index("node 1 lost (it reports DISABLED: it restarted): its arm is out until it rejoins through the "
                      "enable sequence"),
             ev.index("rejoin: ENABLE to node 1 (DISABLED)"),
             ev.index("right arm rejoined: nodes 1, 2 ENABLED again through the enable sequence")]
    assert order == sorted(order), ev
    # the partner board was SAFE (no setpoints once its arm was out): cleared, then enabled
    assert ev.index("rejoin: CLEAR_FAULT to node 2 (SAFE)") < order[2]
    assert not any("node 3" in e or "node 4" in e or "left arm" in e for e in ev), ev
    a = log_analysis(out)
    assert a["log_integrity"]["gaps"] == {} and a["log_integrity"]["truncated"] is False
    p = a["board_power"]
    assert p["node"] == 1
    assert p["off_s"] == pytest.approx(0.95, abs=1e-3) and p["on_s"] == pytest.approx(1.45, abs=1e-3)
    # rejoined within two heartbeat periods (the first heartbeat of the new board may be
    # rejected as out of sequence) and three telemetry periods of the enable sequence
    assert p["enabled_again_s"] is not None
    assert p["on_s"] < p["enabled_again_s"] <= p["on_s"] + 2 * HB_PERIOD + 0.015 + 2e-3, p
    # node 2: SAFE on its watchdog once the master took the arm out (node 1 missing: its last
    # heartbeat before 0.95 s + the timeout); nodes 3 and 4 never
    safe = a["board_safe_s"]
    assert safe["3"] is None and safe["4"] is None and safe["1"] is None, safe
    assert 0.95 - HB_PERIOD + HB_TIMEOUT + WATCHDOG <= safe["2"] <= 0.95 + HB_TIMEOUT + WATCHDOG + 0.02
    # the state the boards' ACTUATOR frames reported, from the log
    from tools.trial import series
    tr = series.load(out / "trial.lcmlog")
    st1 = tr.board_state[:, 0]
    off = (tr.t > p["off_s"] + 1e-3) & (tr.t < p["on_s"])
    assert np.all(st1[off] == -1)  # unpowered: no ACTUATOR frame, no current
    after = st1[tr.t > p["on_s"] + 1e-3]
    enable_t = next(e.utime / 1e6 for e in tr.events
                    if e.kind == "master" and e.detail == "rejoin: ENABLE to node 1 (DISABLED)")
    # a fresh board: DISABLED (zero torque) until the master's ENABLE, never ENABLED by itself
    assert after[0] in (0, 1), after[:5]
    first_enabled = tr.t[np.flatnonzero((st1 == 2) & (tr.t > p["on_s"]))[0]]
    assert first_enabled > enable_t
    i_on = np.flatnonzero(st1 == 2)[0]
    for k in (2, 3):  # the left arm stayed ENABLED throughout
        assert np.all(tr.board_state[i_on:, k] == 2), k
    # the physics stayed admissible through the limp shoulder and its return
    ph = s["physics"]
    assert ph["friction_violations"] == 0 and ph["drive_envelope_violations"] == 0, ph
    return a


def test_board_power_cycle_rejoins_only_through_the_enable_sequence(tmp_path):
    """[faults] board_kill in-process: node 1 loses power at 0.95 s (its motor gets no current,
    no SENSOR frame reaches it) and gets it back at 1.45 s as a fresh board. The master takes
    the right arm out once node 1 is missing, node 2 goes SAFE on its watchdog, the left arm goes
    on; powered again, node 1 reports DISABLED and is ENABLED only by the master's enable
    sequence (CLEAR_FAULT to node 2, ENABLE to both); the log is complete and says all of it."""
    out, s, _ = _board_kill_trial(tmp_path, "inproc")
    assert s["faults"]["board_kill"]["how"] == "in-process: its power cut, then a fresh board"
    _check_board_kill(out, s)
    print("fell:", s["fell"], "max torso pitch:", s["max_torso_pitch_rad"])


def test_board_kill_needs_its_node_and_time_together(tmp_path):
    for faults, msg in (({"board_kill_node": 2}, "faults.board_kill_node and faults.board_kill_s "
                         "go together"),
                        ({"board_kill_node": 2, "board_kill_s": 0.9, "board_restart_s": 0.5},
                         "faults.board_restart_s: 0.5 must be after faults.board_kill_s (0.9)")):
        cfg = tmp_path / "bad.toml"
        cfg.write_text("[faults]\n" + "".join(f"{k} = {v!r}\n" for k, v in faults.items()))
        out = tmp_path / "trial"
        r = run([str(cfg), "--out", str(out), "--transport", "inproc"])
        assert r.returncode == 2 and msg in r.stderr, r.stderr
        assert not out.exists()


@pytest.mark.vcan
def test_board_process_killed_and_restarted_rejoins(tmp_path):
    """[faults] board_kill over vcan: the runner SIGKILLs node 1's armjoint-board process when
    the simulation cuts its power at 0.95 s and starts a new process when the power comes back
    at 1.45 s (the simulation waits for it to be up: SIGUSR2); the new process rejoins only
    through the enable sequence, as in-process, and the whole trial gives the in-process
    trial's numbers (the kill's wall-clock moment changes nothing simulated)."""
    out, s, r = _board_kill_trial(tmp_path, "vcan")
    assert "fault injection: board 1 loses power: SIGKILL board node 1 (armjoint-board)" in r.stderr
    assert "board 1 powered again: board node 1 (armjoint-board, restarted) is up" in r.stderr
    assert s["faults"]["board_kill"]["how"] == ("process killed (killed by signal SIGKILL); new "
                                                "process started (board1-restart1.log)")
    inside = json.loads((out / "logs" / "inside.json").read_text())
    stopped = dict(inside["stopped"])
    assert stopped["board node 1 (armjoint-board)"] == "killed by signal SIGKILL"
    assert stopped["board node 1 (armjoint-board, restarted)"] != "still running"
    assert (out / "logs" / "board1-restart1.log").read_text().startswith("armjoint-board node 1")
    _check_board_kill(out, s)
    ref_dir = tmp_path / "inproc"
    ref_dir.mkdir()
    _, ref, _ = _board_kill_trial(ref_dir, "inproc")
    for k in ("fell", "max_pelvis_pitch_rad", "max_torso_pitch_rad", "peak_hand_force_N",
              "trigger_time_s", "contact_time_s", "master_events", "rejected_frames"):
        assert s[k] == pytest.approx(ref[k], rel=1e-9) if isinstance(ref[k], float) else \
            s[k] == ref[k], (k, s[k], ref[k])


def test_board_dead_from_the_start_gives_no_contact_for_its_arm(tmp_path):
    """Node 1 (right shoulder) without power from t = 0 and never again: the master never sees
    it, so the right arm is never usable, and with no measurement of that arm the planner
    claims no contact for it (it used to take the unmeasured rest angles for a hand that had
    stopped short of the wall); the left arm reaches the wall as without the fault."""
    cfg = short_paper(tmp_path, faults={"board_kill_node": 1, "board_kill_s": 0.0})
    out = tmp_path / "trial"
    r = run([str(cfg), "--out", str(out), "--transport", "inproc", "--no-gif"])
    assert r.returncode == 0, r.stderr[-3000:]
    s = json.loads((out / "summary.json").read_text())
    assert s["faults"]["board_kill"]["how"] == "in-process: its power cut"
    assert "right arm not usable: setpoints stopped" in s["master_events"]
    assert s["contact_time_s"]["right"] is None, s["contact_time_s"]
    assert s["contact_time_s"]["left"] is not None
    a = log_analysis(out)
    assert a["board_power"]["off_s"] == 0.0 and a["board_power"]["on_s"] is None
    assert "fault: board 1 lost power | at t = 0 s, not powered again" in \
        (out / "report.md").read_text()
