"""A trial as arrays: the decoded log turned into the time series the metrics and figures use.

The 500 Hz state is reduced while reading (slim_state) so a two-minute trial stays small; the
other channels are rare and are kept as decoded. Everything here comes from the log alone (the
configuration from WB_CONFIG's config_text), so the analysis needs no other file of the trial.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from . import config as trial_config
from .logread import LogRead, read_log
from .walls import wall_planes


class SlimState(NamedTuple):
    """The fields of robot_state_t the analysis uses."""
    utime: int
    seq: int
    pitch: float           # pelvis (IMU)
    torso_pitch: float
    waist_pitch: float     # URDF WaistLat (NaN when the message has no such joint)
    fallen: bool
    hand_pos: tuple
    hand_force: tuple
    hand_wall_force: tuple
    foot_fz: tuple         # vertical floor force per foot (right, left)
    drive: tuple           # per arm node 1..4: (realized motor torque, drive speed, saturation)
    servo_saturated: tuple  # per joint: the drive torque at its force bound (effort > 0)
    friction_violations: int
    friction_redos: int
    trunk_quat: tuple      # w x y z
    arm_q: tuple           # URDF RShSag, RElbj, LShSag, LElbj [rad]
    joint_names: tuple
    point_names: tuple
    points: tuple
    board_state: tuple = (-1, -1, -1, -1)  # per node 1..4, as its ACTUATOR frame said
    torso_roll: float = math.nan  # chest roll in the world (NaN: a log from before the field)
    arm_wall_force: tuple = (math.nan,) * 3  # walls on the arm links but the hands (NaN: before)


class SlimStatus(NamedTuple):
    """The fields of planner_status_t the analysis uses."""
    utime: int
    seq: int
    triggered: bool
    theta_th: float
    lean: float
    board_rejected: tuple
    decode_errors: int


def _make_slim_state():
    names_cache: list[tuple] = [(), ()]  # point names, joint names: one tuple per run of equals

    def slim(m: Any) -> SlimState:
        names = tuple(m.point_names)
        if names != names_cache[0]:
            names_cache[0] = names  # share one tuple between the states that agree
        joints = tuple(m.joint_names)
        if joints != names_cache[1]:
            names_cache[1] = joints
        waist = m.q[joints.index("WaistLat")] if "WaistLat" in joints else math.nan
        servo = tuple(e > 0 and abs(t) >= e * (1 - 1e-6) for t, e in zip(m.tau, m.joint_effort))
        drive = tuple((float(m.motor_torque[k]), float(m.drive_speed[k]),
                       int(m.drive_saturation[k])) for k in range(4))
        arm_q = tuple(float(m.q[joints.index(n)]) if n in joints else math.nan
                      for n in ("RShSag", "RElbj", "LShSag", "LElbj"))
        return SlimState(int(m.utime), int(m.seq), float(m.pelvis_pitch), float(m.torso_pitch),
                         float(waist), bool(m.fallen),
                         tuple(tuple(r) for r in m.hand_pos),
                         tuple(tuple(r) for r in m.hand_force),
                         tuple(tuple(r) for r in m.hand_wall_force),
                         (float(m.foot_force[0][2]), float(m.foot_force[1][2])), drive, servo,
                         int(m.friction_violations), int(m.friction_redos),
                         tuple(float(x) for x in m.trunk_quat), arm_q, names_cache[1],
                         names_cache[0], tuple(tuple(r) for r in m.points),
                         tuple(int(x) for x in getattr(m, "board_state", (-1,) * 4)),
                         float(getattr(m, "torso_roll", math.nan)),
                         tuple(float(x) for x in getattr(m, "arm_wall_force", (math.nan,) * 3)))
    return slim


def slim_status(m: Any) -> SlimStatus:
    return SlimStatus(int(m.utime), int(m.seq), bool(m.triggered), float(m.theta_th),
                      float(m.lean), tuple(int(x) for x in m.board_rejected),
                      int(m.decode_errors))


def transforms() -> dict:
    """The per-channel reductions to pass to logread.read_log."""
    return {"WB_STATE": _make_slim_state(), "WB_PLANNER": slim_status}


@dataclass
class ArmAlpha:
    """One arm's WB_ALPHA series."""
    t: np.ndarray
    in_contact: np.ndarray
    alpha: np.ndarray
    dp: np.ndarray       # (n, 2)
    hand: np.ndarray     # (n, 2)
    contact_point: np.ndarray
    k_q: np.ndarray      # (n, 2)
    episode: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # contacts so far
    alpha_eq22: np.ndarray = field(default_factory=lambda: np.zeros(0))  # before the bounds
    reference: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))  # dp's reference


@dataclass
class Trial:
    """What the log says about one trial."""
    log: LogRead
    t: np.ndarray                 # state times [s]
    pitch: np.ndarray             # pelvis (IMU) pitch
    torso_pitch: np.ndarray
    torso_roll: np.ndarray        # chest roll in the world (NaN in logs from before the field)
    waist_pitch: np.ndarray       # URDF WaistLat angle
    fallen: np.ndarray
    hand_force: np.ndarray        # (n, 2, 3)
    hand_wall_force: np.ndarray   # (n, 2, 3)
    arm_wall_force: np.ndarray    # (n, 3) the walls on the arm links but the hands
    hand_pos: np.ndarray          # (n, 2, 3)
    foot_fz: np.ndarray           # (n, 2)
    drive_torque: np.ndarray      # (n, 4) realized arm motor torque [Nm]
    drive_speed: np.ndarray       # (n, 4) the speed the drive's envelope was taken at [rad/s]
    drive_saturation: np.ndarray  # (n, 4) bits
    saturated: dict               # joint name -> bool array (n,): its drive at a bound
    friction_violations: np.ndarray  # (n,) the simulation's own per-point count
    friction_redos: np.ndarray
    trunk_quat: np.ndarray        # (n, 4) w x y z
    arm_q: np.ndarray             # (n, 4) URDF RShSag, RElbj, LShSag, LElbj
    board_state: np.ndarray       # (n, 4) the boards' states (BOOT 0 .. SAFE 3, FAULT 4; -1)
    points: np.ndarray            # (n, P, 3), NaN where a state had fewer points
    point_names: tuple
    config: dict | None           # parsed config_text (None when absent or not parsable)
    config_error: str | None
    config_defaulted: list[str]   # schema keys absent from config_text (default used)
    config_msg: Any | None        # the trial_config_t
    sim_model: dict | None        # the simulation's own description (wb::sim::describe)
    pushes: list                  # push_event_t in log order
    plans: list                   # arm_plan_t
    alpha: dict[int, ArmAlpha]
    events: list                  # WB_EVENT planner_event_t
    sim_events: list              # WB_SIM_EVENT planner_event_t
    statuses: list[SlimStatus]
    wall: dict | None = field(default=None)  # rho, mu, present, x_sh0, z_sh0
    # Every wall of WB_CONFIG (tools/trial/walls.py), the primary first: each its distance, yaw,
    # incline, friction, present, and its plane n . p = d in the world (n toward the robot).
    walls: list[dict] = field(default_factory=list)

    def wall_x(self, z: np.ndarray) -> np.ndarray | None:
        """World x of the wall line at heights z in the world's x-z plane (y = 0, the robot's
        start): the primary wall's plane cut there (tools/trial/walls.py). None when there is
        no wall, it is unknown, or it is parallel to that plane (a wall at the robot's side)."""
        w = self.wall
        if not w or not w["present"]:
            return None
        if self.walls:
            nx, _, nz = self.walls[0]["n"]
            if abs(nx) < 1e-6:
                return None
            return (self.walls[0]["d"] - nz * np.asarray(z, float)) / nx
        return w["x_sh0"] + w["rho"] + w["mu"] * (np.asarray(z) - w["z_sh0"])

    def first_event(self, kind: str, arm: int | None = None, sim: bool = False) -> Any | None:
        for e in (self.sim_events if sim else self.events):
            if e.kind == kind and (arm is None or e.arm == arm):
                return e
        return None


# Keys of the simulation's own config description (wb::sim::describe, what wb-sim publishes when
# it is run without the runner's --config-text) that mean a trial-schema key.
SIM_ALIASES = {("wall", "present"): "enabled", ("wall", "distance_m"): "distance",
               ("wall", "incline_mu"): "incline", ("wall", "friction"): "friction",
               ("wall", "yaw_deg"): "yaw"}
# the description's value -> the schema's (the simulation describes the yaw in radians)
SIM_UNITS = {("wall", "yaw_deg"): math.degrees}


SIM_MARKER = "\n# simulation (wb::sim::describe)\n"


def split_config_text(text: str) -> tuple[str | None, str]:
    """config_text -> (the trial config, the simulation's description). wb-sim logs the
    runner's expanded trial config followed by its own description after SIM_MARKER, or only the
    description when it runs without one; each part is TOML on its own (they share table names,
    so the whole text is not)."""
    if SIM_MARKER in text:
        trial, sim = text.split(SIM_MARKER, 1)
        return trial, sim
    return None, text


def parse_sim_model(text: str) -> dict | None:
    """The simulation's description as a dict (its [sea], [wall], [contact] ... tables)."""
    try:
        return tomllib.loads(split_config_text(text)[1])
    except tomllib.TOMLDecodeError:
        return None


def parse_config(text: str) -> tuple[dict | None, str | None, list[str]]:
    """config_text as a dict in the trial schema (tools/trial/config.py): (config, error, the
    keys that were not in the text and got the schema default). The runner logs the expanded
    trial config; a bare wb-sim logs its own description, whose wall keys are mapped."""
    trial, sim = split_config_text(text)
    try:
        raw = tomllib.loads(trial if trial is not None else sim)
    except tomllib.TOMLDecodeError as e:
        return None, f"config_text is not TOML: {e}", []
    out: dict = {}
    defaulted: list[str] = []
    for name, fields in trial_config.SCHEMA.items():
        if name in trial_config.ARRAY_TABLES:
            out[name] = raw.get(name, [])
            continue
        tab = raw.get(name) if isinstance(raw.get(name), dict) else {}
        out[name] = {}
        for k, f in fields.items():
            alias = SIM_ALIASES.get((name, k))
            if k in tab:
                out[name][k] = tab[k]
            elif alias and alias in tab:
                out[name][k] = SIM_UNITS.get((name, k), lambda v: v)(tab[alias])
            else:
                out[name][k] = f.default
                defaulted.append(f"{name}.{k}")
    return out, None, defaulted


def _arr(rows: list, shape_tail: tuple) -> np.ndarray:
    return np.array(rows, float).reshape((len(rows),) + shape_tail)


def build(log: LogRead) -> Trial:
    """Turns a LogRead (read with transforms()) into a Trial."""
    st: list[SlimState] = log.messages["WB_STATE"]
    t = np.array([s.utime for s in st], float) / 1e6
    npts = max((len(s.points) for s in st), default=0)
    pts = np.full((len(st), npts, 3), np.nan)
    for i, s in enumerate(st):
        if s.points:
            pts[i, :len(s.points)] = s.points
    names = max((s.point_names for s in st), key=len, default=())
    cfg_msgs = log.messages["WB_CONFIG"]
    cfg_msg = cfg_msgs[0] if cfg_msgs else None
    cfg, cfg_err, cfg_defaulted = (parse_config(cfg_msg.config_text) if cfg_msg
                                   else (None, "no WB_CONFIG", []))

    alpha: dict[int, ArmAlpha] = {}
    for arm in (0, 1):
        ms = [m for m in log.messages["WB_ALPHA"] if m.arm == arm]
        alpha[arm] = ArmAlpha(
            t=np.array([m.utime for m in ms], float) / 1e6,
            in_contact=np.array([bool(m.in_contact) for m in ms], bool),
            alpha=np.array([m.alpha for m in ms], float),
            dp=_arr([m.dp for m in ms], (2,)), hand=_arr([m.hand for m in ms], (2,)),
            contact_point=_arr([m.contact_point for m in ms], (2,)),
            k_q=_arr([m.k_q for m in ms], (2,)),
            episode=np.array([m.episode for m in ms], int),
            alpha_eq22=np.array([m.alpha_eq22 for m in ms], float),
            reference=_arr([m.reference for m in ms], (2,)))

    joint_names = max((s.joint_names for s in st), key=len, default=())
    saturated = {}
    for j, name in enumerate(joint_names):
        saturated[name] = np.array([len(s.servo_saturated) > j and s.servo_saturated[j]
                                    for s in st], bool)
    node_joint = ("RShSag", "RElbj", "LShSag", "LElbj")
    drive = _arr([[d[0] for d in s.drive] for s in st], (4,))
    speed = _arr([[d[1] for d in s.drive] for s in st], (4,))
    dsat = np.array([[d[2] for d in s.drive] for s in st], int).reshape((len(st), 4))
    for k, name in enumerate(node_joint):
        saturated[name] = saturated.get(name, np.zeros(len(st), bool)) | (dsat[:, k] != 0)
    tr = Trial(log=log, t=t, pitch=np.array([s.pitch for s in st], float),
               torso_pitch=np.array([s.torso_pitch for s in st], float),
               torso_roll=np.array([s.torso_roll for s in st], float),
               waist_pitch=np.array([s.waist_pitch for s in st], float),
               fallen=np.array([s.fallen for s in st], bool),
               hand_force=_arr([s.hand_force for s in st], (2, 3)),
               hand_wall_force=_arr([s.hand_wall_force for s in st], (2, 3)),
               arm_wall_force=_arr([s.arm_wall_force for s in st], (3,)),
               hand_pos=_arr([s.hand_pos for s in st], (2, 3)),
               foot_fz=_arr([s.foot_fz for s in st], (2,)), drive_torque=drive,
               drive_speed=speed, drive_saturation=dsat, saturated=saturated,
               friction_violations=np.array([s.friction_violations for s in st], int),
               friction_redos=np.array([s.friction_redos for s in st], int),
               trunk_quat=_arr([s.trunk_quat for s in st], (4,)),
               arm_q=_arr([s.arm_q for s in st], (4,)),
               board_state=np.array([s.board_state for s in st], int).reshape((len(st), 4)),
               points=pts, point_names=names, config=cfg, config_error=cfg_err,
               config_defaulted=cfg_defaulted,
               config_msg=cfg_msg,
               sim_model=parse_sim_model(cfg_msg.config_text) if cfg_msg else None,
               pushes=list(log.messages["WB_PUSH"]),
               plans=list(log.messages["WB_PLAN"]), alpha=alpha,
               events=list(log.messages["WB_EVENT"]),
               sim_events=list(log.messages["WB_SIM_EVENT"]),
               statuses=list(log.messages["WB_PLANNER"]))
    tr.wall = _wall(tr)
    tr.walls = _walls(tr)
    return tr


def _walls(tr: Trial) -> list[dict]:
    """The walls from WB_CONFIG and the first state's shoulder midpoint O ([] without either)."""
    if tr.config_msg is None or not len(tr.t):
        return []
    names = list(tr.point_names)
    if "r_shoulder" not in names or "l_shoulder" not in names:
        return []
    o = 0.5 * (tr.points[0, names.index("r_shoulder")] + tr.points[0, names.index("l_shoulder")])
    if not np.all(np.isfinite(o)):
        return []
    present = bool(tr.config["wall"]["present"]) if tr.config else True
    return [w.as_dict() for w in wall_planes(tr.config_msg, o, present)]


def _wall(tr: Trial) -> dict | None:
    """The wall line in the world: the sim defines it in the shoulder frame of the first state
    (midpoint of the two shoulder points), x = x_sh0 + rho + mu (z - z_sh0)."""
    rho = mu = None
    if tr.config_msg is not None:
        rho, mu = float(tr.config_msg.wall_distance), float(tr.config_msg.wall_incline)
    elif tr.plans:
        rho, mu = float(tr.plans[0].rho), float(tr.plans[0].mu)
    elif tr.config:
        rho, mu = tr.config["wall"]["distance_m"], tr.config["wall"]["incline_mu"]
    if rho is None or not len(tr.t):
        return None
    names = list(tr.point_names)
    if "r_shoulder" not in names or "l_shoulder" not in names:
        return None
    sh = 0.5 * (tr.points[0, names.index("r_shoulder")] + tr.points[0, names.index("l_shoulder")])
    if not np.all(np.isfinite(sh)):
        return None
    present = bool(tr.config["wall"]["present"]) if tr.config else True
    first_seq = tr.log.seqs["WB_STATE"][0] if tr.log.seqs["WB_STATE"] else None
    return {"rho": rho, "mu": mu, "present": present, "x_sh0": float(sh[0]),
            "z_sh0": float(sh[2]), "first_state_seq": first_seq}


def load(path, progress=None) -> Trial:
    """Reads and builds in one call (what the CLI and the tests use)."""
    return build(read_log(path, transforms(), progress))


def finite(x: float) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)
