"""The trial configuration: one TOML file defines a run.

The schema below is the single list of every key, its type, default, allowed range and meaning.
`load(path)` reads a file, checks it completely before anything starts (an unknown key, a wrong
type, a value out of range, a missing file, a file that sets nothing: a ConfigError naming the
field and what is allowed),
and returns the fully expanded configuration (every default filled in), which the runner writes
into the trial's log so that a log alone says what was run.
"""
from __future__ import annotations

import copy
import math
import stat
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any


class ConfigError(ValueError):
    """A configuration problem; the message names the field (e.g. `push[1].force_n`)."""


@dataclass(frozen=True)
class Field:
    kind: str  # "float", "int", "bool", "str", "vec3", "mat2"
    default: Any
    doc: str
    lo: float | None = None
    hi: float | None = None
    choices: tuple | None = None
    pattern: str | None = None  # a str must match this whole (re.fullmatch)
    pattern_doc: str | None = None  # what the pattern allows, in words

    def describe(self) -> str:
        if self.pattern_doc:
            return self.pattern_doc
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.lo is not None or self.hi is not None:
            return f"a {self.kind} in [{self.lo}, {self.hi}]"
        return f"a {self.kind}"


F = Field
# trial.name is a path component (the default folder trials/<name>-<time>, the report's title):
# only characters that are safe in a file name everywhere, no leading '.' (no '..', no hidden
# folder), bounded so that the folder name stays far below NAME_MAX (255 bytes).
NAME_PATTERN = r"[A-Za-z0-9_][A-Za-z0-9._-]{0,63}"
NAME_DOC = ("1 to 64 characters of A-Z a-z 0-9 . _ -, starting with a letter, a digit or '_' "
            "(not '.': no '..', no hidden folder; not '-': no folder that reads as an option); "
            "it names the folder trials/<name>-<time>")
# Tables with their fields. `push` is an array of tables (several pushes per trial).
SCHEMA: dict[str, dict[str, Field]] = {
    "trial": {
        "name": F("str", "trial", "name of the trial (also the default folder name)",
                  pattern=NAME_PATTERN, pattern_doc=NAME_DOC),
        "duration_s": F("float", 6.0, "simulated duration", 0.1, 120.0),
        "seed": F("int", 1, "seed of every random choice (sensor noise, PSO)", 0, 2**31 - 1),
        "transport": F("str", "auto", "CAN transport: vcan (QEMU guest where the kernel has no "
                       "CAN), inproc (in-process bus), pil (the boards as Cortex-M firmware "
                       "under QEMU, SLCAN over a UART), auto (vcan natively if available, else "
                       "inproc)", choices=("auto", "vcan", "inproc", "pil")),
        "backend": F("str", "float", "numeric backend of the board processes (vcan) or the PIL "
                     "target (pil: fixed = Cortex-M3, float = Cortex-M4F); the in-process "
                     "boards are float", choices=("float", "fixed")),
        "board_stall_ms": F("int", 20000, "the board processes' wall-clock backstop "
                            "(armjoint-board --stall-ms, vcan): no SENSOR frame for this long "
                            "while ENABLED enters SAFE; 0 = off (the slowest guest tick measured "
                            "2.7 s)", 0, 3600000),
        "stop_after_fall_s": F("float", 0.5, "end the trial this long after the fall criterion "
                               "latched (-1: always run the whole duration; no other "
                               "negative)", -1.0, 120.0),
    },
    "wall": {
        "distance_m": F("float", 0.30, "L: wall distance from the shoulder axis, horizontal",
                        0.05, 2.0),
        "incline_mu": F("float", 0.0, "mu of the wall line x = mu z + rho", -1.0, 1.0),
        "friction": F("float", 0.8, "Coulomb friction of the wall contact", 0.0, 2.0),
        "yaw_deg": F("float", 0.0, "the wall turned about the vertical: its normal (from the "
                     "robot toward the wall) at this angle from +x toward the robot's left; "
                     "distance_m is then along that normal from the midpoint of the shoulder "
                     "axes (host_sim/planner sagittal_wall.hpp); eq. 1 is taken along it and "
                     "each arm plans for the wall's line in its own plane", -90.0, 90.0),
        "present": F("bool", True, "false: no wall at all"),
        "belief_offset_m": F("float", 0.0, "what the robot believes: the wall at distance_m + this "
                             "(the paper's robot knows it 'with an accuracy of a few "
                             "centimeters'); eq. 1, eq. 19 and the estimator use the belief, the "
                             "simulation the wall", -0.2, 0.2),
    },
    "extra_wall": {
        "distance_m": F("float", 0.30, "distance along its normal from the midpoint of the "
                        "shoulder axes at the initial stance", 0.05, 2.0),
        "yaw_deg": F("float", 90.0, "its normal's angle from +x toward the left (90: a wall "
                     "at the robot's left side, -90: at its right, 180: behind it)",
                     -180.0, 180.0),
        "incline_mu": F("float", 0.0, "mu: the plane n_h . (p - O) = rho + mu (p_z - O_z)",
                        -1.0, 1.0),
        "friction": F("float", 0.8, "Coulomb friction of its contacts", 0.0, 2.0),
    },
    "push": {
        "start_s": F("float", 0.5, "start time", 0.0, 120.0),
        "duration_s": F("float", 0.2, "duration", 0.001, 10.0),
        "force_n": F("float", 60.0, "magnitude of the force", 0.0, 2000.0),
        "direction": F("vec3", [1.0, 0.0, 0.0], "direction in the world frame (normalized)"),
        "point": F("str", "both_shoulders", "application point",
                   choices=("both_shoulders", "left_shoulder", "right_shoulder", "trunk")),
    },
    "trigger": {
        "x_star_m": F("float", 0.15, "x*: distance from the wall at which the arms move (eq. 1; "
                      "paper: 0.15 m)", 0.0, 1.0),
        "com_height_m": F("float", 0.39, "h: CoM height of eq. 1 (paper: 0.39 m, from its "
                          "theta_th = 0.3672 rad)", 0.1, 1.5),
        "debounce_s": F("float", 0.01, "the lean must exceed theta_th this long", 0.0, 0.5),
        "lean_source": F("str", "shoulder_capture", "x of eq. 1, the robot's horizontal travel "
                         "as it estimates it (IMU, encoders, model): shoulder_capture (the "
                         "shoulders' divergent motion x + x'/omega0: L is the shoulders' distance"
                         " to the wall), capture_point (of the CoM) or com",
                         choices=("shoulder_capture", "capture_point", "com")),
    },
    "reach": {
        "wall": F("str", "standing", "the wall eq. 19 is solved for: standing (as the robot "
                  "knows it standing, rho = L in the shoulder frame of the initial stance: the "
                  "paper's; planned once, at the trigger) or estimated (where the falling robot "
                  "will meet it, from its odometry: predict, replan_period_s)",
                  choices=("standing", "estimated")),
        "predict": F("bool", True, "reach.wall = estimated: plan for the wall where it will be "
                     "when the hand arrives (the trunk keeps moving)"),
        "replan_period_s": F("float", 0.01, "reach.wall = estimated: re-plan while reaching this "
                             "often (0: once, at the trigger)", 0.0, 0.1),
        "approach_clear": F("bool", True, "only postures reached without the hand or elbow "
                            "touching the wall on the way"),
    },
    "stiffness": {
        "kcd": F("mat2", [[2000.0, 0.0], [0.0, 10000.0]],
                 "desired Cartesian stiffness K_Cd [N/m] in the arm's (x, z) frame"),
        "k_qf": F("float", 120.0, "passive spring stiffness", 1.0, 2000.0),
        "k_qi_max": F("float", 120.0, "K_qimax", 1.0, 1000.0),
        "k_qi_min": F("float", 1.0, "small positive lower bound of K_qi (eq. 18)", 0.01, 100.0),
        "damping_c": F("float", 0.04, "damping constant c: d = c k_q (0.04: the best least "
                       "damping of the sampled arm loop, firmware/core README)", 0.0, 0.12),
        "method": F("str", "default", "optimization method", choices=("default", "paper")),
        "mode": F("str", "paper", "the desired stiffness and the damping while a hand is on the "
                  "wall: paper (kcd as given, d = c k_q with damping_c) or impact (for each "
                  "landing, from the approach the robot measures: kcd raised along the wall's "
                  "normal to what stops the trunk before the wall, and c for critical damping; "
                  "host_sim/planner impact.hpp)", choices=("paper", "impact")),
    },
    "alpha": {
        "min": F("float", 0.3, "alpha_min", 0.05, 1.0),
        "rate_hz": F("float", 200.0, "alpha update rate", 200.0, 1000.0),
        "dp_reference": F("str", "plan", "dp of eq. 20 from: plan (where the planned posture "
                          "holds the hand under the arm's own weight: the impedance's equilibrium, "
                          "x_d of eq. 4) or contact (the hand where the contact began)",
                          choices=("plan", "contact")),
    },
    "arms": {
        "enabled": F("bool", True, "false: stabilizer-only control, arms stay down"),
        "rejoin": F("bool", True, "a board that restarts rejoins through the enable sequence "
                    "(the master sends CLEAR_FAULT to its arm's SAFE boards, then ENABLE); "
                    "false: its arm stays out for the rest of the trial"),
    },
    "faults": {
        "frame_loss": F("float", 0.0, "fault injection: probability that one robot-bus frame is "
                        "lost, each direction (master -> boards, boards -> master), "
                        "independently; 0 = none", 0.0, 0.5),
        "frame_loss_seed": F("int", 1, "seed of the loss pattern (same seed, same frames lost)",
                             0, 2**31 - 1),
        "planner_kill_s": F("float", -1.0, "fault injection (vcan): the planner process dies "
                            "(SIGKILL) at this sim time and the trial runs on without it; -1 = "
                            "never", -1.0, 120.0),
        "board_kill_node": F("int", 0, "fault injection: the joint board (node 1..4) that "
                             "loses power at board_kill_s (vcan: its process is SIGKILLed) and "
                             "gets it back at board_restart_s (vcan: a new process); 0 = none",
                             0, 4),
        "board_kill_s": F("float", -1.0, "the sim time board_kill_node loses power; -1 = never",
                          -1.0, 120.0),
        "board_restart_s": F("float", -1.0, "the sim time it is powered again (a fresh board: "
                             "it boots DISABLED and rejoins only through the enable sequence, "
                             "arms.rejoin); -1 = it stays off", -1.0, 120.0),
        "plant_stall_s": F("float", -1.0, "fault injection (vcan): at this sim time the "
                           "simulation stalls (no SENSOR frame, no tick) for plant_stall_for_s "
                           "wall seconds, then goes on; -1 = never", -1.0, 120.0),
        "plant_stall_for_s": F("float", 2.0, "the stall's wall duration: longer than "
                               "trial.board_stall_ms, the boards' backstop takes them to SAFE "
                               "(at most 50 s: the planner process gives up after 60 s "
                               "without a state)", 0.0, 50.0),
    },
    "sim": {
        "step_s": F("float", 0.001, "ODE step: fixed at the boards' 1 kHz period", 0.001, 0.001),
        "state_rate_hz": F("float", 500.0, "LCM state publishing rate", 10.0, 1000.0),
        "max_speed": F("float", 0.0, "at most this many simulated seconds per wall second (0: "
                       "unlimited, the default: in-process the simulation writes the log itself, "
                       "losslessly; 1 paces a run at real time for live tools such as lcm-spy). "
                       "The results do not depend on it", 0.0, 1000.0),
    },
}
# Further walls are in the simulation only (the planner plans for the [wall]; the planar arms
# reach no other). `[[wall]]` (a list) is accepted too: its first entry is the [wall], the
# others become [[extra_wall]] (at most MAX_EXTRA_WALLS: the simulation's bound).
ARRAY_TABLES = {"push", "extra_wall"}
MAX_EXTRA_WALLS = 3


def _check_value(where: str, f: Field, v: Any) -> Any:
    def bad(msg: str) -> ConfigError:
        return ConfigError(f"{where}: {msg}; expected {f.describe()}")

    if f.kind == "bool":
        if not isinstance(v, bool):
            raise bad(f"{v!r} is not true/false")
        return v
    if f.kind == "str":
        if not isinstance(v, str):
            raise bad(f"{v!r} is not a string")
        if f.choices and v not in f.choices:
            raise bad(f"{v!r} is not allowed")
        if f.pattern and not re.fullmatch(f.pattern, v):
            shown = repr(v) if len(v) <= 70 else f"{v[:60]!r}... ({len(v)} characters)"
            raise bad(f"{shown} is not allowed")
        return v
    if f.kind in ("float", "int"):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise bad(f"{v!r} is not a number")
        if f.kind == "int" and not isinstance(v, int):
            raise bad(f"{v!r} is not an integer")
        if isinstance(v, float) and not math.isfinite(v):
            raise bad(f"{v!r} is not finite")
        if (f.lo is not None and v < f.lo) or (f.hi is not None and v > f.hi):
            raise bad(f"{v!r} is out of range")
        return float(v) if f.kind == "float" else int(v)
    if f.kind == "vec3":
        if (not isinstance(v, list) or len(v) != 3 or
                any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v)):
            raise ConfigError(f"{where}: {v!r} is not a list of 3 numbers")
        if not all(math.isfinite(x) for x in v):
            raise ConfigError(f"{where}: {v!r} has a component that is not finite")
        n = math.hypot(*v)  # no overflow: [1e200, 0, 0] is the direction [1, 0, 0]
        if n < 1e-9:
            raise ConfigError(f"{where}: {v!r} has no direction (zero length)")
        return [x / n for x in v]
    if f.kind == "mat2":
        ok = (isinstance(v, list) and len(v) == 2 and
              all(isinstance(r, list) and len(r) == 2 and
                  all(not isinstance(x, bool) and isinstance(x, (int, float)) for x in r)
                  for r in v))
        if not ok:
            raise ConfigError(f"{where}: {v!r} is not a 2x2 matrix [[a, b], [c, d]]")
        if not all(math.isfinite(x) for r in v for x in r):
            raise ConfigError(f"{where}: {v!r} has an entry that is not finite")
        (a, b), (c, d) = v
        if abs(b - c) > 1e-9 * max(1.0, abs(b), abs(c)):
            raise ConfigError(f"{where}: not symmetric ({b} != {c}): a stiffness matrix is")
        if not (a > 0 and a * d - b * c > 0):
            raise ConfigError(f"{where}: not positive definite")
        return [[float(a), float(b)], [float(c), float(d)]]
    raise AssertionError(f.kind)


def _check_table(where: str, table: Any, fields: dict[str, Field]) -> dict:
    if not isinstance(table, dict):
        raise ConfigError(f"{where}: expected a table, got {table!r}")
    for key in table:
        if key not in fields:
            raise ConfigError(f"{where}.{key}: unknown key; known keys: {', '.join(fields)}")
    return {k: (_check_value(f"{where}.{k}", f, table[k]) if k in table else
                copy.deepcopy(f.default)) for k, f in fields.items()}


def expand(raw: dict) -> dict:
    """Checks a parsed configuration and returns it with every default filled in."""
    for key in raw:
        if key not in SCHEMA:
            raise ConfigError(f"{key}: unknown table; known tables: {', '.join(SCHEMA)}")
    raw = _walls_from_list(raw)
    out: dict[str, Any] = {}
    for name, fields in SCHEMA.items():
        if name in ARRAY_TABLES:
            items = raw.get(name, [])
            if isinstance(items, dict):
                items = [items]
            if not isinstance(items, list):
                raise ConfigError(f"{name}: expected [[{name}]] tables")
            out[name] = [_check_table(f"{name}[{i}]", t, fields) for i, t in enumerate(items)]
        else:
            out[name] = _check_table(name, raw.get(name, {}), fields)
    if len(out["extra_wall"]) > MAX_EXTRA_WALLS:
        raise ConfigError(f"extra_wall: {len(out['extra_wall'])} walls; at most "
                          f"{MAX_EXTRA_WALLS} besides [wall]")
    for i, p in enumerate(out["push"]):
        if p["start_s"] >= out["trial"]["duration_s"]:
            raise ConfigError(f"push[{i}].start_s: {p['start_s']} is after the end of the trial "
                              f"(trial.duration_s = {out['trial']['duration_s']})")
    if -1.0 < out["trial"]["stop_after_fall_s"] < 0.0:  # only -1 means "never"
        raise ConfigError(f"trial.stop_after_fall_s: {out['trial']['stop_after_fall_s']} is "
                          "negative; expected a time >= 0, or -1 to always run the whole "
                          "duration")
    for key in ("planner_kill_s", "plant_stall_s", "board_kill_s", "board_restart_s"):
        at = out["faults"][key]
        if -1.0 < at < 0.0:  # only -1 means "never"
            raise ConfigError(f"faults.{key}: {at} is negative; expected a time >= 0, or -1 "
                              "for no fault")
        if at >= out["trial"]["duration_s"]:
            raise ConfigError(f"faults.{key}: {at} is after the end of the trial "
                              f"(trial.duration_s = {out['trial']['duration_s']})")
    f = out["faults"]
    if (f["board_kill_node"] == 0) != (f["board_kill_s"] < 0):
        raise ConfigError("faults.board_kill_node and faults.board_kill_s go together: a node "
                          "1..4 and a time >= 0, or 0 and -1 for no board fault (got node "
                          f"{f['board_kill_node']}, time {f['board_kill_s']})")
    if f["board_restart_s"] >= 0 and not f["board_restart_s"] > f["board_kill_s"] >= 0:
        raise ConfigError(f"faults.board_restart_s: {f['board_restart_s']} must be after "
                          f"faults.board_kill_s ({f['board_kill_s']}), or -1 for no restart")
    if out["stiffness"]["k_qi_min"] >= out["stiffness"]["k_qi_max"]:
        raise ConfigError("stiffness.k_qi_min: must be below stiffness.k_qi_max "
                          f"({out['stiffness']['k_qi_max']})")
    return out


def _walls_from_list(raw: dict) -> dict:
    """`[[wall]]` given as a list: the first is the [wall], the others [[extra_wall]]."""
    walls = raw.get("wall")
    if not isinstance(walls, list):
        return raw
    if not walls:
        raise ConfigError("wall: an empty [[wall]] list; give one [wall] table, or none")
    extra_fields = SCHEMA["extra_wall"]
    out = dict(raw)
    out["wall"] = walls[0]
    extra = []
    for i, w in enumerate(walls[1:], start=1):
        if not isinstance(w, dict):
            raise ConfigError(f"wall[{i}]: expected a table, got {w!r}")
        for key in w:
            if key not in extra_fields:
                raise ConfigError(f"wall[{i}].{key}: not a key of a further wall (only the first "
                                  f"[[wall]] is the robot's: belief, presence); known keys: "
                                  f"{', '.join(extra_fields)}")
        extra.append(w)
    given = raw.get("extra_wall", [])
    out["extra_wall"] = extra + (given if isinstance(given, list) else [given])
    return out


# A trial config is a few kB (the largest scenario is under 3 kB); more is not a config.
MAX_CONFIG_BYTES = 1 << 20


def load(path: str | Path) -> dict:
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{p}: is a folder, not a config file")
    try:
        st = p.stat()
        if not stat.S_ISREG(st.st_mode):  # a FIFO would hang, /dev/zero never end
            raise ConfigError(f"{p}: not a regular file (a config is a TOML file)")
        if st.st_size > MAX_CONFIG_BYTES:
            raise ConfigError(f"{p}: {st.st_size} bytes is not a trial config (at most "
                              f"{MAX_CONFIG_BYTES} bytes)")
        with open(p, "rb") as f:
            data = f.read(MAX_CONFIG_BYTES + 1)
    except FileNotFoundError:
        raise ConfigError(f"{p}: no such file") from None
    except OSError as e:
        raise ConfigError(f"{p}: cannot read it: {e.strerror or e}") from None
    if data.startswith(b"\xef\xbb\xbf"):
        raise ConfigError(f"{p}: starts with a UTF-8 byte-order mark, which TOML does not allow; "
                          "save the file as UTF-8 without BOM")
    try:
        text = data.decode("utf-8")  # TOML is UTF-8 (toml.io, spec 1.0)
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise ConfigError(f"{p}: not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start}, "
                          f"line {line}); TOML files are UTF-8") from None
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{p}: not valid TOML: {e}") from None
    cfg = expand(raw)  # unknown tables and keys first, named
    if not any(raw.values()):
        # An empty file (or only empty tables) would run a default trial nobody asked for
        # (6 s, no push): a file must set something; `[trial] name = ...` is enough.
        raise ConfigError(f"{p}: the config sets nothing (every field would be its default: "
                          "a 6 s trial without a push); set at least one field, e.g. "
                          "[trial] name = \"...\" (examples: tools/scenarios/*.toml)")
    # a companion changed from its default without what it qualifies would be silently
    # ignored (an expanded config, e.g. a trial folder's config.toml, lists it at its default)
    f = cfg["faults"]
    for companion, main, off in (("plant_stall_for_s", "plant_stall_s", -1.0),
                                 ("frame_loss_seed", "frame_loss", 0.0)):
        if f[companion] != SCHEMA["faults"][companion].default and f[main] == off:
            raise ConfigError(f"faults.{companion}: set without faults.{main}, so it would do "
                              "nothing")
    return cfg


def theta_threshold(cfg: dict) -> float:
    """Eq. 1: theta_th = atan((L - x*) / h)."""
    t = cfg["trigger"]
    return math.atan((cfg["wall"]["distance_m"] - t["x_star_m"]) / t["com_height_m"])


def to_toml(cfg: dict) -> str:
    """The expanded configuration as TOML (written into every trial folder)."""
    def val(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(val(x) for x in v) + "]"
        return repr(v)

    lines = []
    for name in SCHEMA:
        if name in ARRAY_TABLES:
            for item in cfg[name]:
                lines.append(f"[[{name}]]")
                lines += [f"{k} = {val(v)}" for k, v in item.items()]
                lines.append("")
        else:
            lines.append(f"[{name}]")
            lines += [f"{k} = {val(v)}" for k, v in cfg[name].items()]
            lines.append("")
    return "\n".join(lines)
