"""Export a trial's LCM log as one MCAP file for Foxglove, Lichtblick, PlotJuggler and Rerun.

    python -m tools.trial.export_mcap LOG [--out FILE] [--candump FILE | --no-candump]
                                      [--force] [--quiet]

LOG is a trial folder (its trial.lcmlog) or an LCM log file. Writes FILE (default: trial.mcap
beside the log) with the official libraries (foxglove-sdk writes the MCAP and the foxglove
schemas; nothing of the format is written here):

  <channel>            every LCM channel under its own name (WB_STATE, WB_PLAN, ...), JSON, with
                       the JSON Schema generated from lcmtypes/*.lcm (tools/trial/lcm_jsonschema.py);
                       every message kept; a channel of a type we do not have: its raw bytes
  /tf                  foxglove.FrameTransforms at every WB_STATE: world -> base_link (the
                       pelvis pose) and every URDF joint, frame ids the URDF's link names
  /scene               foxglove.SceneUpdate: floor, every wall at its yaw (id "wall", extra
                       walls "wall_1".., tools/trial/walls.py; distance, incline, yaw, friction in its
                       metadata), the links as the simulation's collision shapes, contact-force
                       arrows at hands, feet and trunk, planned hand targets, K_Cd and alpha K_C
                       ellipses at each hand
  /robot_description   the URDF with those shapes as visuals (a URDF layer's "topic" source)
  /events              foxglove.Log: trigger, optimization, contact, fall, pushes, the master's
                       health events, each board's state changes (SAFE, FAULT, ...)
  /can/<iface>, /can/<MESSAGE>   vcan trials: every candump frame, and its signals decoded with
                       firmware/protocol/wallbrace.dbc (cantools), one channel per DBC message

Log time is the simulation time: a message's utime x 1000 ns (the sim clock from 0), so a
viewer's timeline is the trial's; the CAN frames get theirs from their wall clock through the
LCM log (tools/trial/can_timeline.py, which says how well: the offset and jitter are in the
file's metadata and printed). Attachments: the original URDF with its license, and the URDF with
the drawn shapes.

Exit status: 0 written (also from a damaged log: what can be read is exported, with a warning),
1 the log or the candump log is missing, unreadable or holds no WB_STATE (or the generated LCM
types are not found), 2 usage (an --out that cannot be written, or that exists without --force).
The file is written under a temporary name in its folder and renamed when complete: a failed or
interrupted export leaves nothing.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LOG_NAME = "trial.lcmlog"
MCAP_NAME = "trial.mcap"
CANDUMP_NAME = "candump-robot.log"

QUIET = False


def say(msg: str) -> None:
    if not QUIET or msg.startswith("WARNING"):
        print(f"export_mcap: {msg}", file=sys.stderr, flush=True)


class ExportError(RuntimeError):
    """The input cannot be exported; the message names the file (exit status 1)."""


def resolve(arg: str) -> Path:
    """The log file of a trial folder or log argument."""
    p = Path(arg)
    return p / LOG_NAME if p.is_dir() else p


# ---- reading ---------------------------------------------------------------------------------

class Event:
    """One LCM event: channel, logger timestamp [us], raw data, decoded message (or None), the
    lcm_jsonschema struct of its type (or None), and its simulation time [us]."""
    __slots__ = ("channel", "stamp", "data", "msg", "struct", "sim_us")

    def __init__(self, channel, stamp, data, msg):
        self.channel, self.stamp, self.data, self.msg = channel, stamp, data, msg
        self.struct = None
        self.sim_us = None


def read_events(log_path: Path):
    """Every event of the log (tools/trial/logread.py: damage found and reported), each decoded
    by its channel's type, or by the type whose LCM fingerprint its data starts with (a channel
    the log table does not list yet); returns (events, LogRead, types)."""
    from . import lcm_jsonschema, lcmtypes
    from .logread import CHANNEL_TYPES, read_log

    events: list[Event] = []
    # the exporter keeps its own list: read_log's per-channel lists get a None per message
    drop = {ch: (lambda m: None) for ch in CHANNEL_TYPES}
    log = read_log(log_path, drop, say, on_event=lambda c, s, d, m: events.append(Event(c, s, d, m)))
    structs = lcm_jsonschema.load_types()
    by_fp = lcmtypes.by_fingerprint()
    for e in events:
        if e.msg is None and e.data[:8] in by_fp:
            try:
                e.msg = by_fp[e.data[:8]].decode(e.data)
            except Exception:  # noqa: BLE001 - a match of the fingerprint only: kept raw
                e.msg = None
        if e.msg is not None:
            e.struct = structs.get(f"{type(e.msg).__module__.split('.')[0]}.{type(e.msg).__name__}")
    return events, log, structs


def assign_times(events: list[Event]):
    """Each event's simulation time [us]: its message's utime; an event without one (a raw
    channel) gets it from its logger timestamp through the others (can_timeline.SimClock).
    Returns the clock (None when it cannot be built)."""
    from .can_timeline import SimClock

    anchors = [(e.stamp, e.msg.utime) for e in events
               if e.msg is not None and hasattr(e.msg, "utime") and e.stamp >= 0]
    try:
        clock = SimClock([a[0] for a in anchors], [a[1] for a in anchors])
    except ValueError:
        clock = None
    for e in events:
        if e.msg is not None and hasattr(e.msg, "utime"):
            e.sim_us = float(e.msg.utime)
        elif clock is not None and e.stamp >= 0:
            e.sim_us = float(clock([e.stamp])[0])
        else:
            e.sim_us = 0.0
    return clock


# ---- writing ---------------------------------------------------------------------------------

def _ns(sim_us: float) -> int:
    return max(0, int(round(sim_us * 1000.0)))


def _ts(sim_us: float):
    from foxglove.messages import Timestamp

    ns = _ns(sim_us)
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


class Writer:
    """The MCAP being written: channels by topic, messages queued with their log time and
    written in time order (a stable sort: same-time messages keep their order)."""

    def __init__(self, path: Path):
        import foxglove

        self.fg = foxglove
        self.ctx = foxglove.Context()  # our own: nothing else in the process logs into it
        self.mcap = foxglove.open_mcap(str(path), allow_overwrite=True, context=self.ctx)
        self.channels: dict = {}
        self.queue: list = []
        self.counts: dict[str, int] = {}

    def json_channel(self, topic: str, schema: dict):
        if topic not in self.channels:
            self.channels[topic] = self.fg.Channel(
                topic, schema=self.fg.Schema(name=schema.get("title", topic),
                                             encoding="jsonschema",
                                             data=json.dumps(schema).encode()),
                message_encoding="json", context=self.ctx)
        return self.channels[topic]

    def typed_channel(self, topic: str, cls):
        if topic not in self.channels:
            self.channels[topic] = cls(topic, context=self.ctx)
        return self.channels[topic]

    def put(self, channel, sim_us: float, payload) -> None:
        self.queue.append((_ns(sim_us), len(self.queue), channel, payload))
        topic = channel.topic() if callable(channel.topic) else channel.topic  # SDK: a method
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def flush_queue(self) -> None:
        self.queue.sort(key=lambda r: (r[0], r[1]))
        for ns, _, ch, payload in self.queue:
            ch.log(json.dumps(payload, separators=(",", ":")).encode()
                   if isinstance(payload, dict) else payload, log_time=ns)
        self.queue = []

    def close(self) -> None:
        self.mcap.close()


RAW_SCHEMA = {
    "$schema": "https://json-schema.org/draft/2020-12/schema", "type": "object",
    "title": "wallbrace.raw_lcm_event",
    "description": "An LCM event of a type not in lcmtypes/: its bytes as logged",
    "properties": {"fingerprint": {"type": "string", "description": "first 8 bytes, hex"},
                   "data": {"type": "string", "contentEncoding": "base64"}},
    "required": ["fingerprint", "data"], "additionalProperties": False}

STRING_SCHEMA = {  # what a URDF layer's topic source reads (the ROS string message's shape)
    "$schema": "https://json-schema.org/draft/2020-12/schema", "type": "object",
    "title": "std_msgs/msg/String", "properties": {"data": {"type": "string"}},
    "required": ["data"], "additionalProperties": False}

BOARD_STATES = {-1: "none", 0: "BOOT", 1: "DISABLED", 2: "ENABLED", 3: "SAFE", 4: "FAULT"}


def _color(rgba):
    from foxglove.messages import Color

    return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _pose(pos, q=(0.0, 0.0, 0.0, 1.0)):
    from foxglove.messages import Pose, Quaternion, Vector3

    return Pose(position=Vector3(x=float(pos[0]), y=float(pos[1]), z=float(pos[2])),
                orientation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))


def _quat(q):
    from foxglove.messages import Quaternion

    return Quaternion(x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3]))


def _vec(v):
    from foxglove.messages import Vector3

    return Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def _kv(d: dict):
    from foxglove.messages import KeyValuePair

    return [KeyValuePair(key=k, value=str(v)) for k, v in d.items()]


def link_entities(robot, sim_us: float) -> list:
    """The robot's drawn shapes, one frame-locked entity per link."""
    from foxglove.messages import CubePrimitive, CylinderPrimitive, SceneEntity, SpherePrimitive, Vector3

    from .urdf_scene import COLORS

    by_link: dict[str, list] = {}
    for s in robot.shapes():
        by_link.setdefault(s.link, []).append(s)
    out = []
    for link, shapes in by_link.items():
        cubes, spheres, cyls = [], [], []
        for s in shapes:
            c = _color(COLORS[s.part])
            if s.kind == "box":
                cubes.append(CubePrimitive(pose=_pose(s.center), size=Vector3(
                    x=s.size[0], y=s.size[1], z=s.size[2]), color=c))
            elif s.kind == "sphere":
                d = 2 * s.radius
                spheres.append(SpherePrimitive(pose=_pose(s.center),
                                               size=Vector3(x=d, y=d, z=d), color=c))
            else:
                d = 2 * s.radius
                cyls.append(CylinderPrimitive(pose=_pose(s.center), size=Vector3(
                    x=d, y=d, z=s.length), bottom_scale=1.0, top_scale=1.0, color=c))
        meta = {"shapes": ", ".join(sorted({s.name for s in shapes})),
                "source": "host_sim/sim/src/robot_shapes.cpp (collision shapes); legs drawn only"}
        out.append(SceneEntity(timestamp=_ts(sim_us), frame_id=link, id=f"link/{link}",
                               frame_locked=True, cubes=cubes, spheres=spheres, cylinders=cyls,
                               metadata=_kv(meta)))
    return out


def wall_entity_id(index: int) -> str:
    """The /scene id of wall `index`: "wall" for the primary, "wall_<k>" for extra wall k-1."""
    return "wall" if index == 0 else f"wall_{index}"


def static_entities(walls, sim_us: float) -> list:
    """The floor and every wall present (urdf_scene.walls_of), each at its yaw."""
    from foxglove.messages import CubePrimitive, SceneEntity, Vector3

    from .urdf_scene import COLORS, WORLD

    out = [SceneEntity(timestamp=_ts(sim_us), frame_id=WORLD, id="floor", cubes=[
        CubePrimitive(pose=_pose((0.2, 0.0, -0.005)), size=Vector3(x=2.0, y=2.0, z=0.01),
                      color=_color(COLORS["floor"]))],
        metadata=_kv({"plane": "z = 0 (the simulation's floor)"}))]
    for wall in walls:
        if not wall.present:
            continue
        c, q, size = wall.box()
        out.append(SceneEntity(timestamp=_ts(sim_us), frame_id=WORLD,
                               id=wall_entity_id(wall.index), cubes=[
            CubePrimitive(pose=_pose(c, q), size=Vector3(x=size[0], y=size[1], z=size[2]),
                          color=_color(COLORS["wall"]))], metadata=_kv(wall.metadata())))
    return out


def force_entity(forces, sim_us: float):
    from foxglove.messages import ArrowPrimitive, SceneEntity

    from .urdf_scene import COLORS, FORCE_SCALE_M_PER_N, WORLD, arrow_quaternion_xyzw
    import numpy as np

    arrows = []
    meta = {"scale_m_per_N": repr(FORCE_SCALE_M_PER_N)}
    for f in forces:
        n = float(np.linalg.norm(f.force))
        length = n * FORCE_SCALE_M_PER_N
        head = min(0.03, 0.4 * length)
        arrows.append(ArrowPrimitive(pose=_pose(f.point, arrow_quaternion_xyzw(f.force)),
                                     shaft_length=max(length - head, 0.0), shaft_diameter=0.008,
                                     head_length=head, head_diameter=0.02,
                                     color=_color(COLORS["force"])))
        meta[f"{f.name}_N"] = f"{n:.2f}"
    return SceneEntity(timestamp=_ts(sim_us), frame_id=WORLD, id="contact_forces",
                       arrows=arrows, metadata=_kv(meta))


def target_entity(plan, frame, sim_us: float):
    from foxglove.messages import SceneEntity, SpherePrimitive, TextPrimitive, Vector3

    from .urdf_scene import ARMS, COLORS, HAND_RADIUS_M, TORSO_LINK

    p = frame.point(plan.hand)
    d = 2 * float(getattr(plan, "hand_radius", HAND_RADIUS_M) or HAND_RADIUS_M)
    name = ARMS.get(int(plan.arm), str(plan.arm))
    return SceneEntity(
        timestamp=_ts(sim_us), frame_id=TORSO_LINK, id=f"target/{name}", frame_locked=True,
        spheres=[SpherePrimitive(pose=_pose(p), size=Vector3(x=d, y=d, z=d),
                                 color=_color(COLORS["target"]))],
        texts=[TextPrimitive(pose=_pose(p + [0, 0, 0.05]), billboard=True, font_size=12,
                             scale_invariant=True, color=_color(COLORS["target"]),
                             text=f"{name} plan {plan.index}")],
        metadata=_kv({"hand_shoulder_frame_m": f"({plan.hand[0]:.4f}, {plan.hand[1]:.4f})",
                      "status": plan.status, "plan_index": plan.index,
                      "frame": "the planner's shoulder frame: shoulder pitch joint, torso axes"}))


def ellipse_entity(ell, arm: int, sim_us: float, scale: float):
    from foxglove.messages import LinePrimitive, LinePrimitiveLineType, Point3, SceneEntity

    from .urdf_scene import ARMS, COLORS, TORSO_LINK

    lines = [LinePrimitive(type=LinePrimitiveLineType.LineLoop, pose=_pose((0, 0, 0)),
                           thickness=3.0, scale_invariant=True,
                           points=[Point3(x=float(p[0]), y=float(p[1]), z=float(p[2]))
                                   for p in pts], color=_color(COLORS[name]))
             for name, pts in ell.lines.items()]
    meta = {"scale_m_per_N_per_m": repr(scale), "alpha": f"{ell.alpha:.4f}",
            "k_cd_N_per_m": _mat(ell.k_cd), "alpha_k_c_N_per_m": _mat(ell.k_c),
            "colors": "blue K_Cd (desired), green alpha K_C (obtained)"}
    return SceneEntity(timestamp=_ts(sim_us), frame_id=TORSO_LINK,
                       id=f"stiffness/{ARMS.get(arm, str(arm))}", frame_locked=True, lines=lines,
                       metadata=_kv(meta))


def _mat(k) -> str:
    return "none" if k is None else json.dumps([[round(float(v), 3) for v in r] for r in k])


def _level(kind: str, detail: str) -> str:
    text = f"{kind} {detail}".lower()
    if kind == "fall":
        return "ERROR"
    # whole words: "default" (the optimization's method) is no fault
    if kind == "fallback" or re.search(r"\b(safe|fault|missing|unreliable|lost)\b", text):
        return "WARN"
    return "INFO"


def event_text(channel: str, m) -> tuple[str | None, str]:
    """(text, level INFO | WARN | ERROR) of an event-like message (a planner_event_t or a
    push_event_t; (None, "") for any other), for the viewers' event logs."""
    if hasattr(m, "kind") and hasattr(m, "detail"):
        side = {0: "right arm", 1: "left arm"}.get(int(getattr(m, "arm", -1)), "")
        text = f"{m.kind}{' (' + side + ')' if side else ''}: {m.detail}".rstrip(": ")
        return text, _level(m.kind, m.detail)
    if hasattr(m, "started") and hasattr(m, "force"):
        f = [float(v) for v in m.force]
        return (f"push {m.index} {'starts' if m.started else 'ends'}: force ({f[0]:.1f}, "
                f"{f[1]:.1f}, {f[2]:.1f}) N for {m.duration:g} s at {m.point}", "INFO")
    return None, ""


def event_log(e: Event):
    """The foxglove.Log of an event-like message, or None."""
    from foxglove.messages import Log, LogLevel

    text, level = event_text(e.channel, e.msg)
    if text is None:
        return None
    lv = {"INFO": LogLevel.Info, "WARN": LogLevel.Warning, "ERROR": LogLevel.Error}[level]
    return Log(timestamp=_ts(e.sim_us), level=lv, message=text, name=e.channel, file="", line=0)


def export(log_path: Path, out: Path, candump: Path | None = None, dbc: Path | None = None,
           progress=say) -> dict:
    """Writes the MCAP of log_path to out (through a temporary file); returns what was written
    (per-topic counts, the CAN alignment check, warnings)."""
    from foxglove.channels import FrameTransformsChannel, LogChannel, SceneUpdateChannel
    from foxglove.messages import FrameTransform, FrameTransforms, Log, LogLevel, SceneUpdate

    from . import can_timeline, lcm_jsonschema, urdf_scene
    from .logread import LogUnreadable

    t0 = time.monotonic()
    try:
        events, log, structs = read_events(log_path)
    except LogUnreadable as e:
        raise ExportError(str(e)) from None
    states = [e for e in events if e.channel == "WB_STATE" and e.msg is not None]
    state_index = {id(e): i for i, e in enumerate(states)}  # event -> row of the kinematics
    if not states:
        why = "the file is empty" if log.size == 0 else log.message()
        raise ExportError(f"{log_path}: no WB_STATE message could be read ({why}); nothing to "
                          "export")
    warnings: list[str] = []
    if not log.intact:
        warnings.append(f"{log_path} is not intact: {log.message()}; exporting what was read")
    clock = assign_times(events)
    cfg = next((e.msg for e in events if e.channel == "WB_CONFIG" and e.msg is not None), None)
    robot = urdf_scene.Robot()
    walls = urdf_scene.walls_of(cfg, states[0].msg,
                                urdf_scene.wall_present(cfg.config_text) if cfg else True)
    frames = urdf_scene.arm_frames(robot)
    k_scale = urdf_scene.stiffness_scale([e.msg for e in events
                                          if e.channel == "WB_PLAN" and e.msg is not None])
    try:
        kin = urdf_scene.kinematics(robot, [e.msg for e in states])
    except KeyError as err:
        raise ExportError(f"{log_path}: {err.args[0]}") from None

    can = None
    if candump is not None:
        import cantools

        try:
            can = can_timeline.read(candump)
        except can_timeline.CandumpError as e:
            raise ExportError(str(e)) from None
        if can.partial_last_line is not None:
            warnings.append(f"{candump}: its last line is cut short (left out): "
                            f"{can.partial_last_line[:60]!r}")
        db = cantools.database.load_file(str(dbc or can_timeline.DBC))
        bad = can_timeline.decode(can.frames, db)
        for why, n in bad.items():
            warnings.append(f"{candump}: {n} frame(s) not decoded ({why}); kept on the raw "
                            "channel")
        if clock is None:
            raise ExportError(f"{log_path}: too few LCM events to align {candump} with")
        can_timeline.align(can.frames, clock)
        statuses = [e.msg for e in events if e.channel == "WB_PLANNER" and e.msg is not None]
        check = can_timeline.check(can.frames, statuses, db)
    progress(f"read {len(events)} events of {log_path.name}"
             + (f" and {len(can.frames)} CAN frames of {candump.name}" if can else ""))

    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.partial-{os.getpid()}")
    w = None
    try:
        w = Writer(tmp)
        enc = lcm_jsonschema.JsonEncoder(structs)
        tf = w.typed_channel("/tf", FrameTransformsChannel)
        scene = w.typed_channel("/scene", SceneUpdateChannel)
        logs = w.typed_channel("/events", LogChannel)
        desc = w.json_channel("/robot_description", STRING_SCHEMA)
        t_start = states[0].sim_us
        primitive = robot.primitive_urdf()
        w.put(desc, 0.0, {"data": primitive})
        w.put(scene, 0.0, SceneUpdate(entities=static_entities(walls, 0.0)
                                      + link_entities(robot, 0.0)))
        plan_of: dict[int, object] = {}
        last_ellipse: dict[int, float] = {}
        wrist_y = {arm: frames[arm].y for arm in frames}
        board = None
        for k, e in enumerate(events):
            if e.msg is None or e.struct is None:  # raw: a type we do not have
                ch = w.json_channel(e.channel, RAW_SCHEMA)
                import base64
                w.put(ch, e.sim_us, {"fingerprint": e.data[:8].hex(),
                                     "data": base64.b64encode(e.data).decode()})
                continue
            ch = w.channels.get(e.channel) or w.json_channel(
                e.channel, lcm_jsonschema.schema(e.struct, structs))
            w.put(ch, e.sim_us, enc.encode(e.msg, e.struct))
            m = e.msg
            if e.channel == "WB_STATE":
                i = state_index[id(e)]
                ts = _ts(e.sim_us)
                b = kin.base[i]
                tfs = [FrameTransform(timestamp=ts, parent_frame_id=urdf_scene.WORLD,
                                      child_frame_id=robot.base, translation=_vec(b[:3, 3]),
                                      rotation=_quat(kin.base_quat[i]))]
                for j in robot.joints:
                    t = kin.local[j.name][i]
                    tfs.append(FrameTransform(timestamp=ts, parent_frame_id=j.parent,
                                              child_frame_id=j.child, translation=_vec(t[:3, 3]),
                                              rotation=_quat(kin.local_quat[j.name][i])))
                w.put(tf, e.sim_us, FrameTransforms(transforms=tfs))
                w.put(scene, e.sim_us, SceneUpdate(entities=[force_entity(
                    urdf_scene.contact_forces(m, kin, i), e.sim_us)]))
                for arm in frames:
                    wrist_y[arm] = float(kin.wrist_y[arm][i])
                now = tuple(int(x) for x in getattr(m, "board_state", ()))
                if board is not None and now != board:
                    for n, (a, b) in enumerate(zip(board, now), 1):
                        if a != b:
                            lv = LogLevel.Warning if b in (3, 4) else LogLevel.Info
                            w.put(logs, e.sim_us, Log(
                                timestamp=_ts(e.sim_us), level=lv, name="boards", file="", line=0,
                                message=f"board {n}: {BOARD_STATES.get(a, a)} -> "
                                        f"{BOARD_STATES.get(b, b)}"))
                board = now
            elif e.channel == "WB_PLAN":
                arm = int(m.arm)
                plan_of[arm] = m
                if arm in frames:
                    frames[arm].y = wrist_y[arm]
                    w.put(scene, e.sim_us, SceneUpdate(entities=[
                        target_entity(m, frames[arm], e.sim_us)]))
            elif e.channel == "WB_ALPHA":
                arm = int(m.arm)
                # 100 Hz per arm is plenty to watch; every message stays on WB_ALPHA itself
                if arm in plan_of and arm in frames and \
                        e.sim_us - last_ellipse.get(arm, -1e18) >= 10_000:
                    last_ellipse[arm] = e.sim_us
                    frames[arm].y = wrist_y[arm]
                    ell = urdf_scene.stiffness_ellipses(plan_of[arm], m, frames[arm], k_scale)
                    w.put(scene, e.sim_us, SceneUpdate(entities=[
                        ellipse_entity(ell, arm, e.sim_us, k_scale)]))
            lg = event_log(e) if e.channel != "WB_STATE" else None
            if lg is not None:
                w.put(logs, e.sim_us, lg)
            if progress and (k + 1) % 5000 == 0:
                progress(f"{k + 1} of {len(events)} events")
        if can is not None:
            for f in can.frames:
                w.put(w.json_channel(f"/can/{f.interface}", can_timeline.FRAME_SCHEMA), f.sim_us,
                      can_timeline.frame_json(f))
                if f.signals is not None:
                    topic = f"/can/{f.message}"
                    ch = w.channels.get(topic) or w.json_channel(
                        topic, can_timeline.message_schema(db.get_message_by_name(f.message)))
                    w.put(ch, f.sim_us, dict(f.signals))
        w.flush_queue()
        w.mcap.attach(log_time=0, create_time=0, name=urdf_scene.URDF_PATH.name,
                      media_type="application/xml", data=urdf_scene.URDF_PATH.read_bytes())
        w.mcap.attach(log_time=0, create_time=0, name=urdf_scene.LICENSE_PATH.name,
                      media_type="text/plain", data=urdf_scene.LICENSE_PATH.read_bytes())
        w.mcap.attach(log_time=0, create_time=0, name="coman_primitives.urdf",
                      media_type="application/xml", data=primitive.encode())
        for path, n in enc.nonfinite.items():
            warnings.append(f"{path}: {n} non-finite value(s) written as null (JSON has no NaN); "
                            "those messages do not validate against the schema")
        meta = {"source_log": str(log_path), "exporter": "tools/trial/export_mcap.py",
                "log_time": "simulation time: utime x 1000 ns, from 0",
                "first_state_s": repr(t_start / 1e6),
                "force_scale_m_per_N": repr(urdf_scene.FORCE_SCALE_M_PER_N),
                "stiffness_scale_m_per_N_per_m": repr(k_scale),
                "log_integrity": log.message(), "lcm_counts": json.dumps(log.counts)}
        if can is not None:
            meta["can_source"] = str(candump)
            meta["can_alignment"] = json.dumps(check)
        w.mcap.write_metadata("wallbrace", meta)
        counts = dict(w.counts)
        w.close()
        w = None
        os.replace(tmp, out)
    except BaseException:
        if w is not None:
            try:
                w.close()
            except Exception:  # noqa: BLE001 - the temporary file goes anyway
                pass
        tmp.unlink(missing_ok=True)
        raise
    result = {"out": str(out), "seconds": time.monotonic() - t0, "topics": counts,
              "lcm_counts": dict(log.counts), "warnings": warnings}
    if can is not None:
        result["can_alignment"] = check
    return result


class UsageError(ValueError):
    """Bad input found before anything is read or written; `status` is the exit status."""

    def __init__(self, msg: str, status: int):
        super().__init__(msg)
        self.status = status


def check_paths(log_arg: str, out_arg: str | None, default_name: str,
                force: bool) -> tuple[Path, Path]:
    """(log, output file) of an exporter's command line, both checked before anything is read
    or written (UsageError: 2 for the output, 1 for a missing log)."""
    from . import paths

    log_path = resolve(log_arg)
    out = Path(out_arg) if out_arg else log_path.with_name(default_name)
    if out.is_dir():
        raise UsageError(f"--out {out}: is a folder; name the {Path(default_name).suffix} file", 2)
    if out.exists() and not force:
        raise UsageError(f"{out} exists: pass --force to replace it", 2)
    try:
        paths.check_output_dir(out.parent, "--out's folder")
    except paths.OutputError as e:
        raise UsageError(str(e), 2) from None
    if not log_path.exists():
        raise UsageError(f"{log_path}: no such file" + (f" (no {LOG_NAME} in the folder)"
                                                        if Path(log_arg).is_dir() else ""), 1)
    return log_path, out


def describe_alignment(check: dict) -> str:
    if check.get("offset_ms") is None:
        return f"CAN alignment: {check.get('master_check', 'not checked')}"
    s = (f"CAN alignment against the planner's frame counts: offset {check['offset_ms']:.3f} ms, "
         f"jitter {check['jitter_ms']:.3f} ms, largest {check['max_abs_ms']:.3f} ms "
         f"({check['master_frames']} planner frames)")
    if check.get("board_frames_in_their_cycle") is not None:
        s += (f"; {100 * check['board_frames_in_their_cycle']:.1f} % of "
              f"{check['board_frames']} board frames inside their cycle")
    return s


def main(argv: list[str] | None = None) -> int:
    doc = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="python -m tools.trial.export_mcap", description=doc[0],
                                 epilog="\n\n".join(doc[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", metavar="LOG", help="trial folder or LCM log file")
    ap.add_argument("--out", metavar="FILE", help=f"MCAP file (default: {MCAP_NAME} beside the log)")
    ap.add_argument("--candump", metavar="FILE",
                    help=f"candump -L log of the robot bus (default: {CANDUMP_NAME} beside the "
                         "log, when there is one)")
    ap.add_argument("--no-candump", action="store_true", help="leave the CAN frames out")
    ap.add_argument("--force", action="store_true", help="replace an existing --out")
    ap.add_argument("--quiet", action="store_true", help="no progress messages (warnings stay)")
    ap.add_argument("--json", action="store_true", help="print what was written as JSON")
    args = ap.parse_args(argv)
    global QUIET
    QUIET = args.quiet

    try:
        log_path, out = check_paths(args.log, args.out, MCAP_NAME, args.force)
    except UsageError as e:
        print(f"export_mcap: {e}", file=sys.stderr)
        return e.status
    candump = None
    if args.candump and args.no_candump:
        print("export_mcap: --candump and --no-candump exclude each other", file=sys.stderr)
        return 2
    if args.candump:
        candump = Path(args.candump)
        if not candump.is_file():
            print(f"export_mcap: --candump {candump}: no such file", file=sys.stderr)
            return 1
    elif not args.no_candump and (log_path.parent / CANDUMP_NAME).is_file():
        candump = log_path.parent / CANDUMP_NAME
    from .lcmtypes import TypesNotFound

    say(f"exporting {log_path} -> {out}")
    try:
        r = export(log_path, out, candump)
    except (ExportError, TypesNotFound) as e:
        print(f"export_mcap: {e}", file=sys.stderr)
        return 1
    except OSError as e:
        print(f"export_mcap: {out}: cannot write it: {e.strerror or e}", file=sys.stderr)
        return 1
    for wmsg in r["warnings"]:
        say(f"WARNING: {wmsg}")
    if "can_alignment" in r:
        say(describe_alignment(r["can_alignment"]))
    say(f"wrote {out} ({out.stat().st_size} bytes, {sum(r['topics'].values())} messages on "
        f"{len(r['topics'])} topics) in {r['seconds']:.1f} s")
    print(json.dumps(r, indent=2) if args.json else out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
