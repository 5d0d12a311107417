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

ARMS = {0: "right", 1: "left"}
KEYS = ("fell", "fall_time_s", "fall_reason", "theta_th_rad", "trigger_time_s", "contact_time_s",
        "max_trunk_pitch_rad", "final_trunk_pitch_rad", "peak_hand_force_N", "optimization",
        "alpha_range", "rejected_frames", "decode_errors", "duration_s", "messages",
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
    m = {
        "fell": fell,
        "fall_time_s": float(tr.t[fall_i]) if fell else None,
        "fall_reason": fall_ev.detail if fall_ev is not None else None,
        "theta_th_rad": th,
        "trigger_time_s": _time(tr.first_event("trigger")),
        "contact_time_s": {name: _time(tr.first_event("contact", arm))
                           for arm, name in ARMS.items()},
        "max_trunk_pitch_rad": float(tr.pitch.max()) if n else None,
        "final_trunk_pitch_rad": float(tr.pitch[-1]) if n else None,
        "peak_hand_force_N": {name: (float(forces[:, arm].max()) if n else None)
                              for arm, name in ARMS.items()},
        "optimization": optimization(tr),
        "alpha_range": alpha_range,
        "rejected_frames": ({str(i + 1): v for i, v in enumerate(last.board_rejected)}
                            if last else None),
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
            "unknown_channels": dict(log.unknown_channels),
            "seq_not_increasing": dict(log.disorder),
            "lcm_reader_stderr": log.reader_stderr[:20],
            "wall": tr.wall}
