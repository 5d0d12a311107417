"""A vcan trial's robot-bus frames (`candump -L`) on the simulation's timeline, decoded with the
project's DBC (cantools).

How the candump clock is aligned to sim time. candump stamps each frame with the wall clock of
the machine it runs on; over vcan that is the machine (or QEMU guest) where lcm-logger records
the trial's LCM log, on the same clock, and every LCM event carries both that clock (the
logger's receive time) and the simulation time of its message (`utime`). The events are the
anchors (sorted by wall time, sim time kept non-decreasing), and a frame's sim time is the sim
time interpolated linearly at its wall time between the two anchors around it. The lockstep
makes that fit well: wb-sim publishes the state of tick k, the planner answers it (its robot-bus
frames, then WB_PLANNER of tick k), and the boards' frames of the next ticks come only after
that answer; so the planner's frames fall between two anchors of the same sim time, and a
board's frame between the states before and after its tick.

How well (`check`, measured on every export, in the MCAP metadata): WB_PLANNER's frame counters
(`frames_sent`, `frames_received` after each cycle) say exactly in which planner cycle each
frame was sent or received, when the counts agree with the candump log (no frame loss). The
planner's own frames (the DBC's PLANNER messages) then have an exact sim time, the cycle's: the
offset is the mean of aligned minus exact, the jitter its standard deviation, with the largest
deviation. A board's frame is known to lie between the cycle before the one that received it
and that one: the fraction inside that interval is reported. Measured on the paper trial cut to
1.2 s over vcan in the QEMU guest: planner frames offset 0.000 ms, jitter 0.001 ms, largest
0.022 ms; every board frame inside its interval (tools/trial/README.md "Viewers").
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DBC = ROOT / "firmware" / "protocol" / "wallbrace.dbc"
# one `candump -L` line: (seconds.micros) interface ID#DATA (classic CAN, 11- or 29-bit ID)
LINE = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#([0-9A-Fa-f]{0,16})$")
MASTER_NODE = "PLANNER"  # the DBC's sender name of the planner (CAN master)


class CandumpError(ValueError):
    """A candump log that cannot be read as one; the message names the file and the line."""


@dataclass
class Frame:
    line: int          # 1-based line of the candump log
    wall_s: float      # candump's timestamp
    interface: str
    can_id: int
    data: bytes
    sim_us: float = math.nan
    message: str | None = None   # DBC message name
    signals: dict | None = None  # cantools' decoding (decode_choices=False)
    error: str | None = None     # why it was not decoded


@dataclass
class Candump:
    path: Path
    frames: list[Frame] = field(default_factory=list)
    partial_last_line: str | None = None  # a last line cut short (the log was being written)


def read(path: Path) -> Candump:
    """Every frame of a candump -L log. A malformed line is an error naming it; only a last
    line without its newline (candump stopped mid-write) is left out, and said."""
    p = Path(path)
    try:
        text = p.read_text()
    except FileNotFoundError:
        raise CandumpError(f"{p}: no such file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise CandumpError(f"{p}: cannot read it as text: {getattr(e, 'strerror', None) or e}") \
            from None
    out = Candump(p)
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    elif lines:  # no newline at the end: the last line may be cut
        last = lines.pop()
        if LINE.match(last.strip()):
            lines.append(last)
        else:
            out.partial_last_line = last
    for n, raw in enumerate(lines, 1):
        m = LINE.match(raw.strip())
        if not m:
            raise CandumpError(f"{p}:{n}: not a candump -L line: {raw[:80]!r}")
        if len(m.group(4)) % 2:
            raise CandumpError(f"{p}:{n}: odd number of data digits: {raw[:80]!r}")
        out.frames.append(Frame(n, float(m.group(1)), m.group(2), int(m.group(3), 16),
                                bytes.fromhex(m.group(4))))
    return out


def decode(frames: list[Frame], db) -> dict[str, int]:
    """Decodes each frame with the DBC; returns the count of frames that did not decode, per
    reason (not in the DBC, or the message's own checks)."""
    bad: dict[str, int] = {}
    for f in frames:
        try:
            msg = db.get_message_by_frame_id(f.can_id)
        except KeyError:
            f.error = f"ID 0x{f.can_id:03X} is not in the DBC"
            bad["not in the DBC"] = bad.get("not in the DBC", 0) + 1
            continue
        f.message = msg.name
        try:
            f.signals = db.decode_message(f.can_id, f.data, decode_choices=False)
        except Exception as e:  # noqa: BLE001 - cantools raises several types
            f.error = f"{msg.name}: {e}"
            bad[msg.name] = bad.get(msg.name, 0) + 1
    return bad


class SimClock:
    """Wall time [us] -> sim time [us] through the LCM log's events (see the module docstring)."""

    def __init__(self, wall_us, sim_us):
        w = np.asarray(wall_us, float)
        s = np.asarray(sim_us, float)
        keep = np.isfinite(w) & np.isfinite(s) & (w >= 0)
        w, s = w[keep], s[keep]
        order = np.argsort(w, kind="stable")
        self.wall = w[order]
        self.sim = np.maximum.accumulate(s[order]) if len(s) else s
        if len(self.wall) < 2:
            raise ValueError("fewer than two LCM events to align the clocks with")

    def __call__(self, wall_us) -> np.ndarray:
        return np.interp(np.asarray(wall_us, float), self.wall, self.sim)


def align(frames: list[Frame], clock: SimClock) -> None:
    t = clock([f.wall_s * 1e6 for f in frames])
    for f, s in zip(frames, t):
        f.sim_us = float(s)


def check(frames: list[Frame], statuses: list, db) -> dict:
    """How well the aligned times fit the planner's frame counters (module docstring).
    statuses: WB_PLANNER messages in log order."""
    out: dict = {"method": "candump wall clock interpolated through the LCM log's events "
                           "(lcm-logger receive time, message utime)",
                 "frames": len(frames)}
    if not statuses or not hasattr(statuses[0], "frames_sent"):
        out["checked"] = "no WB_PLANNER frame counters in the log"
        return out
    masters = set()
    for m in db.messages:
        if MASTER_NODE in (m.senders or []):
            masters.add(m.frame_id)
    is_master = np.array([f.can_id in masters for f in frames], bool)
    t = np.array([f.sim_us for f in frames])
    cyc = np.array([s.utime for s in statuses], float)
    sent = np.array([s.frames_sent for s in statuses])
    recv = np.array([s.frames_received for s in statuses])
    n_m, n_b = int(is_master.sum()), int((~is_master).sum())
    out["master_frames"], out["board_frames"] = n_m, n_b
    out["master_frames_counted"], out["board_frames_counted"] = int(sent[-1]), int(recv[-1])
    if n_m and n_m == sent[-1]:
        k = np.searchsorted(sent, np.arange(1, n_m + 1), "left")  # the cycle that sent it
        err = (t[is_master] - cyc[k]) / 1000.0
        out.update(offset_ms=float(err.mean()), jitter_ms=float(err.std()),
                   max_abs_ms=float(np.abs(err).max()))
    else:
        out["offset_ms"] = None
        out["master_check"] = "the candump log's planner frames differ from the planner's count"
    if n_b and n_b == recv[-1]:
        k = np.searchsorted(recv, np.arange(1, n_b + 1), "left")  # the cycle that received it
        hi = cyc[k]
        lo = cyc[np.maximum(k - 1, 0)]
        tb = t[~is_master]
        inside = (tb >= lo - 1e-3) & (tb <= hi + 1e-3)
        out["board_frames_in_their_cycle"] = float(inside.mean())
        out["board_frames_before_receiving_cycle_ms"] = float(np.median(hi - tb) / 1000.0)
    else:
        out["board_frames_in_their_cycle"] = None
        out["board_check"] = "the candump log's board frames differ from the planner's count"
    return out


def message_schema(msg) -> dict:
    """JSON Schema of one DBC message's decoded signals (cantools, decode_choices=False):
    generated from the DBC, as the LCM schemas are from the .lcm files."""
    props = {}
    for s in msg.signals:
        desc = " ".join(x for x in (s.comment or "", f"[{s.unit}]" if s.unit else "",
                                    f"range [{s.minimum}, {s.maximum}]"
                                    if s.minimum is not None and s.maximum is not None else "")
                        if x)
        props[s.name] = {"type": "number", **({"description": desc} if desc else {})}
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", "type": "object",
            "title": f"wallbrace.dbc.{msg.name}",
            "description": f"{msg.name} (0x{msg.frame_id:03X}) decoded with "
                           "firmware/protocol/wallbrace.dbc by cantools",
            "properties": props, "required": [s.name for s in msg.signals],
            "additionalProperties": False}


FRAME_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "type": "object",
    "title": "wallbrace.can_frame",
    "description": "One classic CAN frame of a candump -L log, as recorded",
    "properties": {
        "interface": {"type": "string"},
        "id": {"type": "integer", "minimum": 0, "maximum": 0x1FFFFFFF,
               "description": "CAN identifier"},
        "dlc": {"type": "integer", "minimum": 0, "maximum": 8},
        "data": {"type": "array", "items": {"type": "integer", "minimum": 0, "maximum": 255},
                 "maxItems": 8},
        "message": {"type": "string", "description": "DBC message name ('' when not in it)"},
        "wall_time_s": {"type": "number", "description": "candump's own timestamp"},
        "line": {"type": "integer", "description": "line of the candump log"}},
    "required": ["interface", "id", "dlc", "data", "message", "wall_time_s", "line"],
    "additionalProperties": False}


def frame_json(f: Frame) -> dict:
    return {"interface": f.interface, "id": f.can_id, "dlc": len(f.data), "data": list(f.data),
            "message": f.message or "", "wall_time_s": f.wall_s, "line": f.line}
