"""report.md: the metrics table, the log's integrity, and the figures of one trial.

Markdown so that it reads as text in a terminal and renders with the figures on any forge or
viewer; figure links are relative so the trial folder can be moved or archived whole.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from .metrics import ARMS

FIGURE_TITLES = {
    "pitch": "Pelvis and torso pitch, the lean theta of eq. 1 against theta_th, and the events",
    "ellipses": "Fig. 4: desired (blue) and obtained (green) Cartesian stiffness ellipses",
    "hand_stiffness": "Fig. 6: hand poses coloured by joint stiffness",
    "alpha_map": "Fig. 7: alpha as a function of the hand displacement dp (eq. 22 over the "
                 "plane from the plan's K_C and K_Cd), with the trial's samples",
    "alpha_dp": "alpha against |dp| in contact",
    "filmstrip": "Fig. 8: stick-figure frames of the trial",
    "filmstrip_top": "The same frames seen from above, every wall at its yaw",
    "gif": "Animation",
}


def _spans_text(spans) -> str:
    """[[a, b], ...] as 'a-b, ...' s; 'none' for no span, '–' when unknown."""
    if spans is None:
        return "–"
    return ", ".join(f"{a:.3f}-{b:.3f}" for a, b in spans) or "none"


def _fmt(v) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, Seconds):
        return f"{v:.3f}"
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    if isinstance(v, dict):
        return ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items())
    return str(v).replace("|", "\\|")


class Seconds(float):
    """A sim time, printed to the millisecond."""


def _t(v):
    """Marks a time (or a list or dict of times) for _fmt: to the millisecond."""
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return Seconds(v)
    if isinstance(v, list):
        return [_t(x) for x in v]
    if isinstance(v, dict):
        return {k: _t(x) for k, x in v.items()}
    return v


def _integrity_section(m: dict, d: dict) -> list[str]:
    li = m["log_integrity"]
    out = ["## Log integrity", ""]
    bad = li["truncated"] or li["corrupt_bytes_skipped"] or li["gaps"] or d["undecodable"]
    if not bad and not d["seq_not_increasing"] and not d.get("seq_discontinuities"):
        out += [f"Intact: every event of `{d['log']}` ({d['log_bytes']} bytes) was read and "
                "decoded, no sequence gap on any channel.", ""]
    else:
        out += [f"> **WARNING: the log is not intact** ({li['message']}). The metrics and figures "
                "below are computed from the part that could be read.", ""]
    out += ["| check | result |", "|---|---|",
            f"| truncated | {_fmt(li['truncated'])}"
            + (f" (last event at byte {d['truncated_at']}, {d['truncated_missing_bytes']} bytes "
               "missing)" if li["truncated"] else "") + " |",
            f"| corrupt bytes skipped | {li['corrupt_bytes_skipped']} |"]
    for r in d["corrupt_regions"]:
        out.append(f"| corrupt region | bytes {r['start']}..{r['end']} ({r['bytes']} B): "
                   f"{r['why']} |")
    if d["salvaged_events"]:
        out.append(f"| intact events next to damage recovered | {d['salvaged_events']} |")
    for ch, gaps in li["gaps"].items():
        desc = ", ".join(f"{n} after seq {a}" for a, n in gaps[:10])
        if len(gaps) > 10:
            desc += f", … ({len(gaps)} gaps)"
        out.append(f"| sequence gaps {ch} | {sum(n for _, n in gaps)} missing: {desc} |")
    for ch, ds in (d.get("seq_discontinuities") or {}).items():
        desc = ", ".join(f"seq {b} after {a}" for a, b in ds[:10])
        out.append(f"| sequence discontinuities {ch} | {len(ds)} (a damaged seq, the count "
                   f"continues; no message missing): {desc} |")
    for ch, n in d["seq_not_increasing"].items():
        out.append(f"| seq not increasing {ch} | {n} messages |")
    for ch, n in d["undecodable"].items():
        out.append(f"| undecodable {ch} | {n} events |")
    for ch, n in d["unknown_channels"].items():
        out.append(f"| unknown channel {ch} | {n} events (not decoded) |")
    if not li["gaps"]:
        out.append("| sequence gaps | none |")
    out.append("")
    if d["lcm_reader_stderr"]:
        out += ["What LCM's reader printed while reading:", "", "```"]
        out += d["lcm_reader_stderr"] + ["```", ""]
    return out


def _metrics_section(m: dict, d: dict) -> list[str]:
    rows = [("fell", m["fell"]), ("fall time [s]", _t(m["fall_time_s"])),
            ("fall reason", m["fall_reason"]),
            ("theta_th [rad]", f"{_fmt(m['theta_th_rad'])} (from {d['theta_th_source']})"),
            ("trigger time [s]", _t(m["trigger_time_s"]))]
    for name in ARMS.values():
        rows.append((f"contact time {name} [s]", _t(m["contact_time_s"][name])))
        spans = m.get("contacts_s", {}).get(name) or []
        rows.append((f"hand on the wall, {name} (the planner's contacts) [s]",
                     ", ".join(f"{_fmt(_t(a))}-{_fmt(_t(b)) if b is not None else 'end'}"
                               for a, b in spans) or None))
    rows += [("max lean theta (eq. 1) [rad]", m["max_lean_rad"]),
             ("max / final pelvis pitch [rad]", [m["max_pelvis_pitch_rad"],
                                                 m["final_pelvis_pitch_rad"]]),
             ("max / final torso pitch [rad]", [m["max_torso_pitch_rad"],
                                                m["final_torso_pitch_rad"]]),
             ("max abs / final torso roll [rad]", [m.get("max_abs_torso_roll_rad"),
                                                   m.get("final_torso_roll_rad")]),
             ("max waist flexion / extension [rad]", [m["max_waist_flexion_rad"],
                                                      m["max_waist_extension_rad"]])]
    for name in ARMS.values():
        rows.append((f"peak hand force {name} [N]", m["peak_hand_force_N"][name]))
        rows.append((f"peak wall force on the {name} hand, normal / tangential [N]",
                     m["peak_hand_wall_force_N"][name]))
        rows.append((f"plan in force at contact, {name}", m["final_plan"][name]))
    for name in ARMS.values():
        rows.append((f"alpha range in contact, {name}", m["alpha_range"][name]))
        f = (m.get("alpha_in_contact") or {}).get(name)
        if f and f["cycles"]:
            rows.append((f"alpha in contact, {name}: at alpha_min / between / at 1 (of "
                         f"{f['cycles']} cycles)",
                         f"{100 * f['at_min']:.0f} % / {100 * f['between']:.0f} % / "
                         f"{100 * f['at_max']:.0f} %"))
    rows += [("frames rejected by board 1..4", m["rejected_frames"]),
             ("board SAFE after ENABLED, node 1..4 [s]", m["board_safe_s"]),
             ("board power off / on / ENABLED again (fault) [s]",
              None if m["board_power"] is None else
              f"node {m['board_power']['node']}: {_fmt(m['board_power']['off_s'])} / "
              f"{_fmt(m['board_power']['on_s'])} / {_fmt(m['board_power']['enabled_again_s'])}"),
             ("master decode errors", m["decode_errors"]),
             ("duration [s]", m["duration_s"])]
    out = ["## Metrics", "", "| metric | value |", "|---|---|"]
    out += [f"| {k} | {_fmt(v)} |" for k, v in rows]
    out.append("")
    ph = m["physics"]
    out += ["### Physics (admissibility of the simulation)", "",
            f"Friction model: {ph['friction_model']} (|f.t1|, |f.t2| <= mu f.n per contact point),"
            f" wall mu {_fmt(ph['wall_friction'])}, floor mu {_fmt(ph['floor_friction'])}.", "",
            "| check | value |", "|---|---|",
            f"| hand-wall samples outside the friction pyramid | {ph['friction_violations']} |",
            f"| contact points outside their pyramid (simulation's count) | "
            f"{ph['friction_violation_points_sim']} |",
            f"| extra solves for the friction bounds | {ph['friction_redos']} |",
            f"| arm drive torques outside the drive's envelope | "
            f"{_fmt(ph['drive_envelope_violations'])} |",
            f"| peak vertical foot force [N] | {_fmt(ph['peak_foot_force_N'])} |",
            f"| arm links (not the hands) on a wall [s], peak force [N] | "
            f"{_spans_text(ph.get('arm_links_on_wall_s'))}, "
            f"{_fmt(ph.get('peak_arm_link_wall_force_N'))} |"]
    rc = d.get("reach") or {}
    for name in ARMS.values():
        r = rc.get(name)
        if r:
            out.append(f"| {name} hand: first wall force / contact detected / delay [s] | "
                       f"{_fmt(r['first_force_s'])} / {_fmt(r['detected_s'])} / "
                       f"{_fmt(r['detection_delay_s'])} |")
            out.append(f"| {name} hand at its first force: from the planned point [m], joints "
                       f"from the plan [rad], plans made | {_fmt(r['hand_miss_m'])}, "
                       f"{_fmt(r['joint_miss_rad'])}, {_fmt(r['plans'])} |")
    ct = d.get("contact_truth") or {}
    for name in ARMS.values():
        c = ct.get(name)
        if not c:
            continue
        for k, r in enumerate(c["contacts"], 1):
            if r["force_s"] is None:
                out.append(f"| {name} hand, contact {k}: detected {_fmt(_t(r['detected_s']))} s "
                           f"| **no wall force then** (a false contact) |")
                continue
            out.append(f"| {name} hand, contact {k}: wall force {_fmt(_t(r['force_s'][0]))}-"
                       f"{_fmt(_t(r['force_s'][1]))} s; the planner's {_fmt(_t(r['detected_s']))}-"
                       f"{_fmt(_t(r['lost_s'])) if r['lost_s'] is not None else 'end'} s | "
                       f"touch detected {1e3 * r['touch_delay_s']:+.0f} ms, left detected "
                       + (f"{1e3 * r['loss_delay_s']:+.0f} ms" if r["loss_delay_s"] is not None
                          else "–") + " after the force |")
        if c["missed_force_spans_s"]:
            out.append(f"| {name} hand: wall force the planner did not see as a contact [s] | "
                       + ", ".join(f"{_fmt(_t(a))}-{_fmt(_t(b))}"
                                   for a, b in c["missed_force_spans_s"]) + " |")
    sat = ph["drive_saturation"]
    out.append("| drives saturated (fraction of samples) | "
               + (_fmt(sat) if sat else "none") + " |")
    out.append("")
    opt = m["optimization"]
    out += ["### Optimization (first WB_PLAN of the right arm)", ""]
    if opt is None:
        out += ["No WB_PLAN message: the trigger did not fire, or no arm planned (a wall parallel "
                "to the planar arms: the optimization events say so), or its plan is not in the "
                "log.", ""]
    else:
        out += ["| field | value |", "|---|---|"]
        out += [f"| {k} | {_fmt(v)} |" for k, v in opt.items()]
        out.append("")
    out += ["### Messages per channel", "", "| channel | messages |", "|---|---|"]
    out += [f"| {ch} | {n} |" for ch, n in m["messages"].items()]
    out.append("")
    return out


def write(outdir: Path, metrics: dict, details: dict, figures: dict,
          run_section: str | None = None) -> Path:
    """Writes outdir/report.md (and analysis.json: the metrics and the details) and returns the
    report's path. run_section: how the trial ran, from its summary.json (tools.trial.run's
    run_section), appended when the trial folder has one."""
    outdir.mkdir(parents=True, exist_ok=True)
    lines = [f"# Trial analysis: {Path(details['log']).name}", "",
             f"Computed from the log alone: `{details['log']}`. Times are simulation times.", ""]
    lines += _integrity_section(metrics, details)
    lines += _metrics_section(metrics, details)
    lines += ["## Figures", ""]
    for name, (path, reason) in figures.items():
        title = FIGURE_TITLES.get(name, name)
        lines.append(f"### {title}")
        lines.append("")
        if reason is None:
            rel = os.path.relpath(path, outdir)
            lines.append(f"![{title}]({Path(rel).as_posix()})")
        else:
            lines.append(f"Not drawn: {reason}.")
        lines.append("")
    if details.get("wall") and details["wall"].get("first_state_seq") not in (0, None):
        lines += ["Note: the first WB_STATE in the log has seq "
                  f"{details['wall']['first_state_seq']}, so the wall line (defined in the "
                  "shoulder frame of the first state) is drawn from a later state.", ""]
    report = outdir / "report.md"
    report.write_text("\n".join(lines) + "\n" + (run_section or ""))
    (outdir / "analysis.json").write_text(
        json.dumps({"metrics": metrics, "details": details}, indent=2) + "\n")
    return report
