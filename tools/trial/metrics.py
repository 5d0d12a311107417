"""The trial metrics recomputed from the log alone, with the keys and meaning of summary.json.

summary.json is written by the runner from the simulation's in-run bookkeeping; computing the same
object independently from what was logged is the check that the log (and hence every figure made
from it) says what happened. Times are simulation times [s] (utime / 1e6); arm 0 is right.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from .series import Trial
from .walls import WallPlane

ARMS = {0: "right", 1: "left"}
KEYS = ("fell", "fall_time_s", "fall_reason", "theta_th_rad", "max_lean_rad", "trigger_time_s",
        "contact_time_s", "max_pelvis_pitch_rad", "final_pelvis_pitch_rad", "max_torso_pitch_rad",
        "final_torso_pitch_rad", "max_abs_torso_roll_rad", "final_torso_roll_rad",
        "max_waist_flexion_rad",
        "max_waist_extension_rad", "peak_hand_force_N",
        "peak_hand_wall_force_N", "physics", "optimization", "final_plan", "alpha_range",
        "alpha_in_contact", "contacts_s", "rejected_frames", "board_safe_s", "board_power", "decode_errors", "duration_s", "messages",
        "log_integrity")


def _num(x: Any) -> float | None:
    """A JSON-safe float: NaN and infinities become null."""
    x = float(x)
    return x if math.isfinite(x) else None


def _time(e: Any | None) -> float | None:
    return None if e is None else e.utime / 1e6


def theta_th(tr: Trial) -> tuple[float | None, str]:
    """The eq. 1 threshold and where it came from: the planner's own value when it published one,
    else atan((L - x*) / h) from the logged configuration."""
    for s in tr.statuses:
        if math.isfinite(s.theta_th):
            return s.theta_th, "WB_PLANNER"
    if tr.config:
        L = tr.config["wall"]["distance_m"]
        t = tr.config["trigger"]
        used = ("wall.distance_m", "trigger.x_star_m", "trigger.com_height_m")
        dflt = [k for k in used if k in tr.config_defaulted]
        return (math.atan((L - t["x_star_m"]) / t["com_height_m"]),
                "config (eq. 1)" + (f", schema defaults for {', '.join(dflt)}" if dflt else ""))
    return None, "unknown (no WB_PLANNER, no parsable WB_CONFIG)"


def optimization(tr: Trial) -> dict | None:
    """The first right-arm WB_PLAN: the eq. 19 answer the trial used."""
    p = next((p for p in tr.plans if p.arm == 0), None)
    if p is None:
        return None
    return {"method": p.method, "norm": p.norm, "status": p.status, "feasible": bool(p.feasible),
            "fallback": bool(p.fallback), "q": [_num(v) for v in p.q],
            "q_urdf": [_num(v) for v in p.q_urdf], "k_qi": [_num(v) for v in p.k_qi],
            "k_q": [_num(v) for v in p.k_q], "cost": _num(p.cost),
            "solve_time_us": _num(p.solve_time_us)}


def wall_force_components(f: np.ndarray, incline: float, yaw: float = 0.0) -> np.ndarray:
    """(..., 3) wall forces on the robot -> (..., 3) [normal, up the wall, lateral]: the
    simulation's pyramid axes of the wall (host_sim/sim contact.hpp, tools/trial/walls.py),
    n = (mu z - n_h) / sqrt(1 + mu^2) toward the robot, n_h = (cos yaw, sin yaw, 0), t1 = z in
    the wall plane, t2 = n x t1. robot_state_t's hand force is the sum over every wall: with
    extra walls a hand on two walls at once is not one pyramid's (the simulation's own per-point
    count, friction_violations of WB_STATE, is the check then)."""
    w = WallPlane(0, 0.0, yaw, incline, 0.0, np.zeros(3))
    n, t1 = w.normal, w.up()
    t2 = np.cross(n, t1)
    return np.stack([f @ n, f @ t1, f @ t2], axis=-1)


def inside_friction_pyramid(c: np.ndarray, mu: float) -> np.ndarray:
    """c[..., 3] = [normal, t1, t2]: every friction component within mu times the normal force
    (1 uN + 0.1%: the simulation's fixed-point tolerance)."""
    cap = mu * np.maximum(c[..., 0], 0.0)
    return np.maximum(np.abs(c[..., 1]), np.abs(c[..., 2])) <= cap + 1e-6 + 1e-3 * cap


def drive_envelope(sea: dict, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """What the arm drive can deliver at motor speed w: the voltage envelope within the current
    limit and the gear's rating, from the drive's parameters (the simulation's [sea] table),
    written here independently of host_sim/sim drive_envelope()."""
    n, kt, r = sea["gear_ratio"], sea["torque_constant"], sea["winding_resistance"]
    vt = n * kt * sea["voltage_max"] / r
    be = n * n * kt * kt / r
    cur = n * kt * sea["current_max"]
    g = sea["gear_torque_limit"]
    w = np.asarray(w, float)
    lo = np.maximum(-vt - be * w, -cur)
    hi = np.minimum(vt - be * w, cur)
    empty = lo > hi
    lo = np.where(empty, np.where(w > 0, -cur, cur), lo)
    hi = np.where(empty, lo, hi)
    below, above = hi < -g, lo > g
    lo2 = np.where(below, hi, np.where(above, lo, np.maximum(lo, -g)))
    hi2 = np.where(below, hi, np.where(above, lo, np.minimum(hi, g)))
    return lo2, hi2


SAFE = 3  # wb_board_state WB_STATE_SAFE (firmware/app/wb_board.h)


def board_safe(tr: Trial) -> dict:
    """Per node: when its board first reported SAFE after having been ENABLED (the watchdog,
    a fault or a SAFE command; from the state messages' board_state), else None."""
    out = {}
    for k in range(4):
        col = tr.board_state[:, k] if len(tr.t) else np.zeros(0, int)
        enabled = np.flatnonzero(col == 2)
        safe = np.flatnonzero(col == SAFE)
        safe = safe[safe > enabled[0]] if len(enabled) else safe[:0]
        out[str(k + 1)] = float(tr.t[safe[0]]) if len(safe) else None
    return out


def board_power(tr: Trial) -> dict | None:
    """[faults] board_kill: which board lost power and when (the simulation's events), when it
    got it back, and when it reported ENABLED again after that (its ACTUATOR frames' state in
    the state messages; None: it never did); None without the fault."""
    off = tr.first_event("board_power_off", sim=True)
    if off is None:
        return None
    node = int(off.detail.split()[1])  # "board N loses power"
    on = tr.first_event("board_power_on", sim=True)
    again = None
    if on is not None and len(tr.t):
        col = tr.board_state[:, node - 1]
        idx = np.flatnonzero((col == 2) & (tr.t >= on.utime / 1e6))
        again = float(tr.t[idx[0]]) if len(idx) else None
    return {"node": node, "off_s": _time(off), "on_s": _time(on), "enabled_again_s": again}


def physics(tr: Trial) -> dict:
    """The physics block of summary.json, recomputed from the log."""
    sim = tr.sim_model or {}
    wall = sim.get("wall", {})
    mu = float(wall.get("friction", tr.config["wall"]["friction"] if tr.config else 0.8))
    incline, yaw = float(wall.get("incline", 0.0)), float(wall.get("yaw", 0.0))
    n = len(tr.t)
    out: dict[str, Any] = {"friction_model": "pyramid", "wall_friction": mu,
                           "floor_friction": sim.get("contact", {}).get("floor_friction")}
    c = wall_force_components(tr.hand_wall_force, incline, yaw) if n else np.zeros((0, 2, 3))
    touching = np.linalg.norm(tr.hand_wall_force, axis=2) > 0 if n else np.zeros((0, 2), bool)
    out["friction_violations"] = int((touching & ~inside_friction_pyramid(c, mu)).sum())
    out["friction_violation_points_sim"] = int(tr.friction_violations.sum())
    out["friction_redos"] = int(tr.friction_redos.sum())
    if "sea" in sim and n:
        lo, hi = drive_envelope(sim["sea"], tr.drive_speed)
        tol = 1e-9 * (1 + np.abs(tr.drive_torque))
        out["drive_envelope_violations"] = int(((tr.drive_torque < lo - tol) |
                                                (tr.drive_torque > hi + tol)).sum())
    else:
        out["drive_envelope_violations"] = None
    out["drive_saturation"] = {name: float(a.mean()) for name, a in tr.saturated.items()
                               if n and a.any()}
    out["peak_foot_force_N"] = {name: (float(tr.foot_fz[:, arm].max()) if n else None)
                                for arm, name in ARMS.items()}
    # the arm links but the hands on a wall (an upper arm leaning on a side wall): ground truth
    # (the summary's C++ StateRecord the same; None for a log from before the field)
    f = np.linalg.norm(tr.arm_wall_force, axis=1) if n else np.zeros(0)
    known = bool(np.isfinite(f).all())
    out["arm_links_on_wall_s"] = ([list(s) for s in force_spans(tr.t, f > 0)] if known
                                  else None)
    out["peak_arm_link_wall_force_N"] = (float(f.max()) if n else 0.0) if known else None
    return out


def final_plan(tr: Trial) -> dict:
    """Per arm, the plan in force when the hand reached the wall: the last WB_PLAN of that arm
    up to its contact event, and how many plans it took; null without a contact."""
    out = {}
    for arm, name in ARMS.items():
        e = tr.first_event("contact", arm)
        plans = [p for p in tr.plans if p.arm == arm and (e is None or p.utime <= e.utime)]
        if e is None or not plans:
            out[name] = None
            continue
        p = plans[-1]
        out[name] = {"plans": len(plans), "q_urdf": [_num(v) for v in p.q_urdf],
                     "hand": [_num(v) for v in p.hand], "k_qi": [_num(v) for v in p.k_qi]}
    return out


def contacts(tr: Trial) -> dict:
    """Per arm, every contact as the planner saw it: [touched, left] from its contact and
    contact_lost events (left None: still on the wall at the end), as summary.json's contacts_s."""
    out = {}
    for arm, name in ARMS.items():
        spans: list[list] = []
        for e in tr.events:
            if e.arm != arm:
                continue
            if e.kind == "contact":
                spans.append([e.utime / 1e6, None])
            elif e.kind == "contact_lost" and spans:
                spans[-1][1] = e.utime / 1e6
        out[name] = spans
    return out


def alpha_in_contact(tr: Trial) -> dict:
    """Per arm, the WB_ALPHA cycles in contact and the fractions of them with alpha at alpha_min,
    strictly between its bounds, and at 1 (summary.json's alpha_in_contact). alpha_min is the
    trial's alpha.min (the schema default when the log has no config)."""
    from .config import SCHEMA
    lo = float(tr.config["alpha"]["min"]) if tr.config else SCHEMA["alpha"]["min"].default
    out = {}
    for arm, name in ARMS.items():
        a = tr.alpha[arm].alpha[tr.alpha[arm].in_contact]
        n = len(a)
        at_min, at_max = int((a <= lo).sum()), int((a >= 1).sum())
        out[name] = {"cycles": n, "at_min": at_min / n if n else None,
                     "between": (n - at_min - at_max) / n if n else None,
                     "at_max": at_max / n if n else None}
    return out


def wall_force_spans(tr: Trial, arm: int) -> list[tuple[float, float]]:
    """The stretches of state messages with a wall force on the hand (ground truth): (first,
    last) state time of each."""
    if not len(tr.t):
        return []
    return force_spans(tr.t, np.linalg.norm(tr.hand_wall_force[:, arm], axis=1) > 0)


def force_spans(t: np.ndarray, on: np.ndarray) -> list[tuple[float, float]]:
    """(first, last) time of each run of True in `on`."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(int), [0]])))
    return [(float(t[a]), float(t[b - 1])) for a, b in zip(edges[::2], edges[1::2])]


def contact_truth(tr: Trial) -> dict:
    """How the planner's contacts match the wall's force on each hand (ground truth, not in
    summary.json): per planner contact, the force stretch it overlaps, the delay of its start
    after that stretch's first force and of its end after the stretch's last force (the planner
    says the hand left the wall); the force stretches no contact overlaps (missed), and the
    contacts no force stretch overlaps (false)."""
    out = {}
    planned = contacts(tr)
    end = float(tr.t[-1]) if len(tr.t) else 0.0
    for arm, name in ARMS.items():
        spans = wall_force_spans(tr, arm)
        used = set()
        rows = []
        for on, off in planned[name]:
            hi = off if off is not None else end
            hit = [i for i, (a, b) in enumerate(spans) if a <= hi + 0.02 and b >= on - 0.02]
            used.update(hit)
            if not hit:
                rows.append({"detected_s": on, "lost_s": off, "force_s": None,
                             "touch_delay_s": None, "loss_delay_s": None})
                continue
            a, b = spans[hit[0]][0], spans[hit[-1]][1]
            rows.append({"detected_s": on, "lost_s": off, "force_s": [a, b],
                         "touch_delay_s": on - a,
                         "loss_delay_s": None if off is None else off - b})
        missed = [list(s) for i, s in enumerate(spans) if i not in used]
        out[name] = {"contacts": rows, "missed_force_spans_s": missed,
                     "false_contacts": sum(r["force_s"] is None for r in rows)}
    return out


def rotation(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def reach(tr: Trial) -> dict:
    """How each hand met the wall, from the log's ground truth (not in summary.json): the first
    state with a wall force on the hand, the planner's contact event against it, and the hand and
    joints at that moment against the plan then in force (its hand point mapped to the world
    through the true shoulder point and torso axes, compared in the torso's sagittal plane)."""
    out = {}
    names = list(tr.point_names)
    for arm, name in ARMS.items():
        touching = np.linalg.norm(tr.hand_wall_force[:, arm], axis=1) > 0 if len(tr.t) else []
        first = int(np.argmax(touching)) if len(tr.t) and touching.any() else None
        e = tr.first_event("contact", arm)
        r: dict[str, Any] = {"first_force_s": float(tr.t[first]) if first is not None else None,
                             "detected_s": _time(e)}
        r["detection_delay_s"] = (r["detected_s"] - r["first_force_s"]
                                  if None not in (r["detected_s"], r["first_force_s"]) else None)
        plans = [p for p in tr.plans if p.arm == arm and first is not None and
                 p.utime / 1e6 <= tr.t[first] + 1e-9]
        sh = f"{'r' if arm == 0 else 'l'}_shoulder"
        if first is not None and plans and sh in names:
            p = plans[-1]
            rot = rotation(tr.trunk_quat[first])
            planned = (tr.points[first, names.index(sh)] + p.hand[0] * rot[:, 0] +
                       p.hand[1] * rot[:, 2])
            d = tr.hand_pos[first, arm] - planned
            sag = d - d.dot(rot[:, 1]) * rot[:, 1]
            r["hand_miss_m"] = float(np.linalg.norm(sag))
            r["joint_miss_rad"] = float(np.max(np.abs(tr.arm_q[first, 2 * arm:2 * arm + 2] -
                                                      np.array(p.q_urdf))))
            r["plans"] = len(plans)
        else:
            r["hand_miss_m"] = r["joint_miss_rad"] = r["plans"] = None
        out[name] = r
    return out


def _fall_time(tr, fall_ev, fall_i) -> float:
    """The simulation's own fall time, the value summary.json has: wb-sim's fall event carries
    it (the 1 ms step it latched); the first fallen state message (the state rate, 2 ms at
    500 Hz) only when the event is missing (a damaged log)."""
    if fall_ev is not None and math.isfinite(fall_ev.value) and fall_ev.value > 0:
        return float(fall_ev.value)
    return float(tr.t[fall_i])


def compute(tr: Trial) -> dict:
    """The summary.json object (same keys, same values) from the log alone."""
    log = tr.log
    n = len(tr.t)
    fell = bool(tr.fallen.any()) if n else False
    fall_i = int(np.argmax(tr.fallen)) if fell else None
    fall_ev = tr.first_event("fall", sim=True)
    th, _ = theta_th(tr)
    forces = np.linalg.norm(tr.hand_force, axis=2) if n else np.zeros((0, 2))
    last = tr.statuses[-1] if tr.statuses else None
    alpha_range = {}
    for arm, name in ARMS.items():
        a = tr.alpha[arm]
        sel = a.alpha[a.in_contact]
        alpha_range[name] = [float(sel.min()), float(sel.max())] if sel.size else None
    sim_wall = (tr.sim_model or {}).get("wall", {})
    wall_c = (wall_force_components(tr.hand_wall_force, float(sim_wall.get("incline", 0.0)),
                                    float(sim_wall.get("yaw", 0.0)))
              if n else np.zeros((0, 2, 3)))
    leans = [s.lean for s in tr.statuses if math.isfinite(s.lean)]
    m = {
        "fell": fell,
        "fall_time_s": _fall_time(tr, fall_ev, fall_i) if fell else None,
        "fall_reason": fall_ev.detail if fall_ev is not None else None,
        "theta_th_rad": th,
        "max_lean_rad": max([0.0] + leans) if tr.statuses else None,
        "trigger_time_s": _time(tr.first_event("trigger")),
        "contact_time_s": {name: _time(tr.first_event("contact", arm))
                           for arm, name in ARMS.items()},
        "max_pelvis_pitch_rad": float(tr.pitch.max()) if n else None,
        "final_pelvis_pitch_rad": float(tr.pitch[-1]) if n else None,
        "max_torso_pitch_rad": float(tr.torso_pitch.max()) if n else None,
        "final_torso_pitch_rad": float(tr.torso_pitch[-1]) if n else None,
        "max_abs_torso_roll_rad": (float(np.nanmax(np.abs(tr.torso_roll)))
                                   if n and np.isfinite(tr.torso_roll).any() else None),
        "final_torso_roll_rad": (float(tr.torso_roll[-1])
                                 if n and math.isfinite(tr.torso_roll[-1]) else None),
        "max_waist_flexion_rad": (float(max(0.0, np.nanmax(tr.waist_pitch)))
                                  if n and np.isfinite(tr.waist_pitch).any() else None),
        "max_waist_extension_rad": (float(max(0.0, np.nanmax(-tr.waist_pitch)))
                                    if n and np.isfinite(tr.waist_pitch).any() else None),
        "peak_hand_force_N": {name: (float(forces[:, arm].max()) if n else None)
                              for arm, name in ARMS.items()},
        "peak_hand_wall_force_N": {
            name: ({"normal": float(max(0.0, wall_c[:, arm, 0].max())),
                    "tangential": float(np.hypot(wall_c[:, arm, 1], wall_c[:, arm, 2]).max())}
                   if n else None) for arm, name in ARMS.items()},
        "physics": physics(tr),
        "optimization": optimization(tr),
        "final_plan": final_plan(tr),
        "alpha_range": alpha_range,
        "alpha_in_contact": alpha_in_contact(tr),
        "contacts_s": contacts(tr),
        "rejected_frames": ({str(i + 1): v for i, v in enumerate(last.board_rejected)}
                            if last else None),
        "board_safe_s": board_safe(tr),
        "board_power": board_power(tr),
        "decode_errors": last.decode_errors if last else None,
        "duration_s": float(tr.t[-1]) if n else None,
        "messages": dict(log.counts),
        "log_integrity": log.integrity(),
    }
    assert tuple(m) == KEYS
    return json_safe(m)


def json_safe(v: Any) -> Any:
    """v with every non-finite float replaced by None, so the JSON is strict (no NaN)."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, dict):
        return {k: json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [json_safe(x) for x in v]
    return v


def details(tr: Trial) -> dict:
    """What the report adds to the metrics: where values came from and the log's damage in full
    (offsets), kept apart so the metrics object stays comparable key for key with summary.json."""
    log = tr.log
    _, th_src = theta_th(tr)
    return {"log": str(log.path), "log_bytes": log.size, "theta_th_source": th_src,
            "config_error": tr.config_error, "config_defaulted": tr.config_defaulted,
            "corrupt_regions": [{"start": r.start, "end": r.end, "bytes": r.size, "why": r.why}
                                for r in log.regions],
            "truncated_at": log.truncated_at, "truncated_missing_bytes": log.truncated_missing,
            "salvaged_events": log.salvaged, "undecodable": dict(log.undecodable),
            "reach": reach(tr),
            "contact_truth": contact_truth(tr),
            "unknown_channels": dict(log.unknown_channels),
            "seq_not_increasing": dict(log.disorder),
            "seq_discontinuities": {ch: [list(x) for x in ds]
                                    for ch, ds in log.discontinuities.items()},
            "lcm_reader_stderr": log.reader_stderr[:20],
            "wall": tr.wall}
