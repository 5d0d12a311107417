"""trial.mcap (tools/trial/export_mcap.py) read back with the official reader (mcap, with
mcap-protobuf-support for the foxglove messages), against the trial's LCM log read with LCM's own
reader: the channel set and the per-channel counts, every JSON message valid against its schema
and equal to its LCM message field by field, log time = sim time, the transforms composed to
`world` putting the URDF's links at WB_STATE's stick points, the wall where the config puts it,
the scene's forces, targets and ellipses, the events, the URDF; the converter's command line and
its refusals; the export of the 4 s paper trial within 10 s; over vcan, the CAN channel with
every candump frame and the DBC's signals, aligned to sim time within stated bounds.

Nothing here lists the fields of an LCM type: they come from lcmtypes/*.lcm (a field the lead
adds is checked like the others)."""
from __future__ import annotations

import base64
import json
import math
import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from trial_helpers import BIN, ROOT, run, short_paper, timed

sys.path.insert(0, str(ROOT))
from tools.trial import lcm_jsonschema, urdf_scene  # noqa: E402

# The URDF link whose origin each WB_STATE stick point is (host_sim/sim/src/simulator.cpp,
# kStickLinks, in stick_point_names() order).
STICK_LINKS = {"r_sole": "r_sole", "r_ankle": "RFoot", "r_knee": "RLowLeg",
               "r_hip": "RThighUpLeg", "r_shoulder": "RShp", "r_elbow": "RElb",
               "r_wrist": "r_wrist", "l_sole": "l_sole", "l_ankle": "LFoot", "l_knee": "LLowLeg",
               "l_hip": "LThighUpLeg", "l_shoulder": "LShp", "l_elbow": "LElb",
               "l_wrist": "l_wrist", "waist": "Waist", "torso": "DWYTorso"}
VIEWER_TOPICS = {"/tf", "/scene", "/events", "/robot_description"}


class JsonDecoders:
    """The reader's decoder factory for JSON channels (mcap ships none: it is json.loads)."""

    def decoder_for(self, message_encoding, schema):
        return json.loads if message_encoding == "json" else None


class Mcap:
    """Everything of one MCAP file, read once with the official reader."""

    def __init__(self, path: Path):
        from mcap.reader import make_reader
        from mcap_protobuf.decoder import DecoderFactory

        with open(path, "rb") as f:
            r = make_reader(f, decoder_factories=[DecoderFactory(), JsonDecoders()])
            self.summary = r.get_summary()
            self.header = r.get_header()
            self.metadata = {m.name: m.metadata for m in r.iter_metadata()}
            self.attachments = {a.name: a.data for a in r.iter_attachments()}
            self.messages: dict[str, list] = {}
            self.schemas: dict[str, object] = {}
            self.encodings: dict[str, str] = {}
            for schema, channel, message, decoded in r.iter_decoded_messages(log_time_order=True):
                self.messages.setdefault(channel.topic, []).append(
                    (message.log_time, message.data, decoded))
                self.schemas[channel.topic] = schema
                self.encodings[channel.topic] = channel.message_encoding
        self.counts = {c.topic: self.summary.statistics.channel_message_counts.get(c.id, 0)
                       for c in self.summary.channels.values()}

    def json(self, topic: str) -> list[tuple[int, dict]]:
        return [(t, json.loads(d)) for t, d, _ in self.messages.get(topic, [])]


def lcm_log(path: Path) -> list[tuple[str, int, bytes]]:
    """(channel, logger timestamp, data) of every event, with LCM's reader."""
    import lcm

    return [(e.channel, e.timestamp, e.data) for e in lcm.EventLog(str(path), "r")]


def lcm_classes():
    from tools.trial import lcmtypes

    return lcmtypes.by_fingerprint()


def unrow(v):
    """A JSON value with lcm_jsonschema's inner-dimension objects taken back to nested lists."""
    if isinstance(v, list):
        return [unrow(x) for x in v]
    if isinstance(v, dict) and set(v) == {lcm_jsonschema.ROW}:
        return unrow(v[lcm_jsonschema.ROW])
    return v


def same(a, b, path):
    """LCM value a (lists, tuples, numbers, strings) equals JSON value b."""
    if isinstance(a, map):  # lcm-gen's Python decodes a boolean array as a map object
        a = list(a)
    if isinstance(a, (list, tuple)):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert (b is None and not math.isfinite(a)) or b == a, path  # doubles survive JSON
    else:
        assert b == a, path


@pytest.fixture(scope="module")
def mcap(viewer_trial):
    return Mcap(viewer_trial / "trial.mcap")


@pytest.fixture(scope="module")
def log(viewer_trial):
    return lcm_log(viewer_trial / "trial.lcmlog")


def test_channels_and_counts_equal_the_lcm_log(mcap, log):
    lcm_counts = Counter(ch for ch, _, _ in log)
    assert lcm_counts["WB_STATE"] == 2001  # the 4 s trial at 500 Hz, from t = 0
    lcm_topics = {t: n for t, n in mcap.counts.items() if t not in VIEWER_TOPICS}
    assert lcm_topics == dict(lcm_counts)  # every channel, every message, nothing else
    assert set(mcap.counts) == set(lcm_counts) | VIEWER_TOPICS  # no CAN: in-process
    for t, msgs in mcap.messages.items():
        assert len(msgs) == mcap.counts[t], t
    assert mcap.counts["/tf"] == lcm_counts["WB_STATE"]  # one FrameTransforms per state
    assert json.loads(mcap.metadata["wallbrace"]["lcm_counts"]) == dict(lcm_counts)


def test_every_json_message_is_valid_against_its_generated_schema(mcap):
    import jsonschema

    types = lcm_jsonschema.load_types()
    checked = 0
    for topic, schema in mcap.schemas.items():
        if mcap.encodings[topic] != "json":
            assert schema.encoding == "protobuf" and schema.name.startswith("foxglove."), topic
            continue
        assert schema.encoding == "jsonschema", topic
        doc = json.loads(schema.data)
        jsonschema.Draft202012Validator.check_schema(doc)
        v = jsonschema.Draft202012Validator(doc)
        if topic not in VIEWER_TOPICS:  # an LCM channel: the schema of its .lcm type
            st = types[doc["title"]]
            assert list(doc["properties"]) == [m.name for m in st.members], topic
            assert doc == lcm_jsonschema.schema(st, types), topic
        for _, data in mcap.json(topic):
            errors = list(v.iter_errors(data))
            assert not errors, f"{topic}: {errors[0].message}"
            checked += 1
    assert checked > 7000


def test_json_equals_the_lcm_messages_at_their_sim_time(mcap, log):
    """Every field of every message, in order per channel, and log time = utime x 1000 ns."""
    classes = lcm_classes()
    queues = {t: mcap.json(t) for t in mcap.schemas if t not in VIEWER_TOPICS}
    # same-time messages of one channel keep their order: compare in the log's order
    pos = Counter()
    for ch, _, data in log:
        cls = classes[data[:8]]
        m = cls.decode(data)
        t, js = queues[ch][pos[ch]]
        pos[ch] += 1
        assert t == m.utime * 1000, (ch, m.seq)
        assert list(js) == list(m.__slots__), ch
        for f in m.__slots__:
            same(getattr(m, f), unrow(js[f]), f"{ch}[{m.seq}].{f}")
    assert sum(pos.values()) == len(log)


def compose(transforms) -> dict[str, np.ndarray]:
    """World pose of every child frame of one foxglove.FrameTransforms (parents first or not)."""
    from scipy.spatial.transform import Rotation

    par = {}
    for t in transforms:
        m = np.eye(4)
        m[:3, :3] = Rotation.from_quat([t.rotation.x, t.rotation.y, t.rotation.z,
                                        t.rotation.w]).as_matrix()
        m[:3, 3] = [t.translation.x, t.translation.y, t.translation.z]
        par[t.child_frame_id] = (t.parent_frame_id, m)
    out: dict[str, np.ndarray] = {}

    def world(link):
        if link == urdf_scene.WORLD:
            return np.eye(4)
        if link not in out:
            p, m = par[link]
            out[link] = world(p) @ m
        return out[link]

    for link in par:
        world(link)
    return out


def test_transforms_put_the_links_at_the_stick_points_within_1_mm(mcap):
    states = dict(mcap.json("WB_STATE"))
    robot = urdf_scene.Robot()
    worst = 0.0
    for t, _, tf in mcap.messages["/tf"]:
        poses = compose(tf.transforms)
        assert set(poses) == set(robot.links)  # every URDF link, rooted at world
        s = states[t]
        for name, p in zip(s["point_names"], unrow(s["points"])):
            worst = max(worst, float(np.linalg.norm(poses[STICK_LINKS[name]][:3, 3] - p)))
        for arm, wrist in ((0, "r_wrist"), (1, "l_wrist")):
            worst = max(worst, float(np.linalg.norm(poses[wrist][:3, 3] - s["hand_pos"][arm]["row"])))
    assert worst < 1e-3, worst
    print(f"largest link-origin error over {len(states)} states: {worst * 1e3:.4f} mm")


def test_batch_kinematics_equals_the_urdf_librarys_own():
    robot = urdf_scene.Robot()
    rng = np.random.default_rng(1)
    n = 7
    q = {j.name: rng.uniform(-1.5, 1.5, n) for j in robot.joints if j.type != "fixed"}
    local = robot.batch_local(q, n)
    for j in robot.joints:
        for i in range(n):
            ref = robot.urdf._forward_kinematics_joint(
                j, q=None if j.type == "fixed" else float(q[j.name][i]))[0]
            assert np.allclose(local[j.name][i], ref, atol=1e-12), j.name


def wall_face(entity) -> tuple[np.ndarray, np.ndarray]:
    """The wall slab's face toward the robot: (a point on it, its normal toward the robot)."""
    from scipy.spatial.transform import Rotation

    c = entity.cubes[0]
    o = c.pose.orientation
    r = Rotation.from_quat([o.x, o.y, o.z, o.w]).as_matrix()
    centre = np.array([c.pose.position.x, c.pose.position.y, c.pose.position.z])
    return centre - r[:, 0] * 0.5 * c.size.x, -r[:, 0]


def test_the_wall_is_where_the_config_puts_it(mcap):
    cfg = mcap.json("WB_CONFIG")[0][1]
    s0 = mcap.json("WB_STATE")[0][1]
    pts = dict(zip(s0["point_names"], unrow(s0["points"])))
    sh = 0.5 * (np.array(pts["r_shoulder"]) + np.array(pts["l_shoulder"]))
    walls = [e for _, _, u in mcap.messages["/scene"] for e in u.entities if e.id == "wall"]
    assert len(walls) == 1 and walls[0].frame_id == "world"
    p, n = wall_face(walls[0])
    L, mu = cfg["wall_distance"], cfg["wall_incline"]
    assert L == 0.30
    # the simulation's wall: x = x_sh0 + L + mu (z - z_sh0), normal (-1, 0, mu)/|.|
    assert p[0] == pytest.approx(sh[0] + L + mu * (p[2] - sh[2]), abs=1e-9)
    assert n == pytest.approx(np.array([-1.0, 0.0, mu]) / math.hypot(1, mu), abs=1e-12)
    meta = {kv.key: kv.value for kv in walls[0].metadata}
    assert float(meta["distance_m"]) == L and float(meta["incline_mu"]) == mu
    assert float(meta["friction"]) == cfg["wall_friction"]


@pytest.mark.parametrize("mu", [0.0, 0.25, -0.1])
def test_an_inclined_walls_face_is_the_simulations_plane(mu):
    from types import SimpleNamespace

    w = urdf_scene.Wall(0.35, mu, 0.8, np.array([0.02, 0.0, 0.8]))
    c, q, size = w.box()
    fake = SimpleNamespace(cubes=[SimpleNamespace(
        pose=SimpleNamespace(position=SimpleNamespace(x=c[0], y=c[1], z=c[2]),
                             orientation=SimpleNamespace(x=q[0], y=q[1], z=q[2], w=q[3])),
        size=SimpleNamespace(x=size[0], y=size[1], z=size[2]))])
    p, n = wall_face(fake)
    assert n == pytest.approx(w.normal, abs=1e-12)
    for z in (0.1, 0.8, 1.4):  # any point of the face is on the plane
        q_ = p + np.cross(n, [0, 1, 0]) * (z - p[2]) / np.cross(n, [0, 1, 0])[2]
        assert q_[0] == pytest.approx(w.x_at(q_[2]), abs=1e-12)


def test_scene_forces_targets_and_ellipses(mcap):
    states = dict(mcap.json("WB_STATE"))
    forces = {}
    entities = Counter()
    for t, _, u in mcap.messages["/scene"]:
        for e in u.entities:
            entities[e.id.split("/")[0]] += 1
            if e.id == "contact_forces":
                forces[t] = e
    robot = urdf_scene.Robot()
    assert entities["link"] == len({s.link for s in robot.shapes()})
    assert entities["floor"] == 1 and len(forces) == len(states)
    arrows = 0
    for t, e in forces.items():
        s = states[t]
        f = [s["hand_force"][0]["row"], s["hand_force"][1]["row"], s["foot_force"][0]["row"],
             s["foot_force"][1]["row"], s["trunk_wall_force"]]
        mags = sorted(np.linalg.norm(v) for v in f if np.linalg.norm(v) >= urdf_scene.FORCE_MIN_N)
        drawn = sorted((a.shaft_length + a.head_length) / urdf_scene.FORCE_SCALE_M_PER_N
                       for a in e.arrows)
        assert drawn == pytest.approx(mags, rel=1e-9, abs=1e-9), t
        arrows += len(e.arrows)
    assert arrows >= 2 * len(states)  # both feet always carry the robot
    plans = mcap.json("WB_PLAN")
    assert entities["target"] == len(plans) > 0
    assert entities["stiffness"] > 0
    first_plan = min(t for t, _ in plans)
    ell = [(t, e) for t, _, u in mcap.messages["/scene"] for e in u.entities
           if e.id.startswith("stiffness/")]
    assert min(t for t, _ in ell) >= first_plan
    for _, e in ell:
        assert {len(line.points) for line in e.lines} <= {48} and 1 <= len(e.lines) <= 2


def test_events_are_foxglove_logs_at_their_sim_time(mcap):
    logs = mcap.messages["/events"]
    text = [(t, d.message) for t, _, d in logs]
    ev = mcap.json("WB_EVENT")
    trig = [t for t, e in ev if e["kind"] == "trigger"]
    assert trig and any(t == trig[0] and m.startswith("trigger") for t, m in text)
    # every contact and every contact that ended, per arm (the paper trial: three each)
    for kind in ("contact", "contact_lost"):
        times = sorted(t for t, e in ev if e["kind"] == kind)
        assert len(times) >= 2
        assert sorted(t for t, m in text if m.startswith(kind + " ")) == times
    pushes = mcap.json("WB_PUSH")
    assert len([m for _, m in text if m.startswith("push")]) == len(pushes) == 6
    assert any(m.startswith("end") for _, m in text)
    for t, _, d in logs:  # the Log's own timestamp is the log time
        assert d.timestamp.seconds * 10**9 + d.timestamp.nanos == t  # google.protobuf.Timestamp


def test_urdf_attachment_and_robot_description(mcap, tmp_path):
    import yourdfpy

    assert mcap.attachments[urdf_scene.URDF_PATH.name] == urdf_scene.URDF_PATH.read_bytes()
    assert urdf_scene.LICENSE_PATH.name in mcap.attachments
    (desc,) = mcap.json("/robot_description")
    assert desc[0] == 0
    f = tmp_path / "desc.urdf"
    f.write_text(desc[1]["data"])
    u = yourdfpy.URDF.load(str(f), load_meshes=False, build_scene_graph=False)
    ref = urdf_scene.Robot().urdf
    assert {j.name for j in u.robot.joints} == {j.name for j in ref.robot.joints}
    for j in ref.robot.joints:
        assert np.allclose(u.joint_map[j.name].origin, j.origin, atol=1e-9), j.name
    vis = [v for link in u.robot.links for v in link.visuals]
    assert vis and all(v.geometry.mesh is None for v in vis)  # primitives, no missing STL


def test_converter_command_line(tmp_path, viewer_trial):
    def cli(*a):
        return subprocess.run([sys.executable, "-m", "tools.trial.export_mcap", *map(str, a)],
                              cwd=ROOT, capture_output=True, text=True, timeout=300)

    r = cli("--help")
    assert r.returncode == 0 and "trial.mcap" in r.stdout and "--candump" in r.stdout
    r = cli(tmp_path / "nope.lcmlog", "--out", tmp_path / "x.mcap")
    assert r.returncode == 1 and "nope.lcmlog: no such file" in r.stderr
    r = cli(viewer_trial)  # its trial.mcap exists
    assert r.returncode == 2 and "--force" in r.stderr
    r = cli(viewer_trial, "--out", tmp_path)
    assert r.returncode == 2 and "is a folder" in r.stderr
    # a log without a WB_STATE: named, exit 1, nothing written (not even the temporary file)
    import lcm

    from tools.trial import lcmtypes

    bad = tmp_path / "bad" / "trial.lcmlog"
    bad.parent.mkdir()
    w = lcm.EventLog(str(bad), "w", overwrite=True)
    cfg = lcmtypes.load().trial_config_t()
    cfg.config_text = "x"
    w.write_event(0, "WB_CONFIG", cfg.encode())
    w.close()
    r = cli(bad)
    assert r.returncode == 1 and "no WB_STATE message" in r.stderr and str(bad) in r.stderr
    assert sorted(p.name for p in bad.parent.iterdir()) == ["trial.lcmlog"]


def test_export_of_the_4_s_trial_takes_at_most_10_s(viewer_trial, tmp_path):
    """CPU time of the whole command (interpreter, imports, reading, writing), which a loaded
    machine cannot inflate; the wall time is printed beside it."""
    r, cpu, wall = timed([sys.executable, "-m", "tools.trial.export_mcap", str(viewer_trial),
                          "--out", str(tmp_path / "t.mcap"), "--json", "--quiet"])
    assert r.returncode == 0, r.stderr
    print(f"export_mcap of the 4 s paper trial: {cpu:.1f} s CPU, {wall:.1f} s wall")
    assert cpu <= 10.0


# ---- over vcan: the robot bus on the same timeline ------------------------------------------

@pytest.fixture(scope="module")
def vcan_trial(tmp_path_factory, lcm_types):
    if not (BIN / "wb-sim").exists():
        pytest.skip(f"no {BIN}/wb-sim: build the host side first (make)")
    tmp = tmp_path_factory.mktemp("vcan")
    out = tmp / "trial"
    # 0.6 s: the enable sequence, setpoints, telemetry and heartbeats of all four boards, the
    # push starting (the config refuses a push after the end)
    r = run([str(short_paper(tmp, duration=0.6)), "--out", str(out), "--transport", "vcan",
             "--no-gif"], timeout=1800)
    assert r.returncode == 0, r.stderr[-3000:]
    return out, Mcap(out / "trial.mcap")


@pytest.mark.vcan
def test_vcan_trial_has_every_candump_frame_and_the_dbcs_signals(vcan_trial):
    import cantools

    out, m = vcan_trial
    lines = (out / "candump-robot.log").read_text().splitlines()
    frames = m.json("/can/vcan0")
    assert len(frames) == len(lines) > 300
    by_line = {f["line"]: (t, f) for t, f in frames}
    db = cantools.database.load_file(str(ROOT / "firmware" / "protocol" / "wallbrace.dbc"))
    want: dict[str, Counter] = {}
    for n, line in enumerate(lines, 1):
        stamp, iface, frame = line.split()
        cid, data = frame.split("#")
        _, f = by_line[n]
        assert (f["interface"], f["id"], bytes(f["data"]), f["dlc"]) == \
            (iface, int(cid, 16), bytes.fromhex(data), len(data) // 2)
        assert f["wall_time_s"] == float(stamp[1:-1])
        msg = db.get_message_by_frame_id(int(cid, 16))
        sig = db.decode_message(int(cid, 16), bytes.fromhex(data), decode_choices=False)
        want.setdefault(msg.name, Counter())[json.dumps(sig, sort_keys=True)] += 1
    got = {}
    for topic in m.schemas:
        if topic.startswith("/can/") and topic != "/can/vcan0":
            got[topic[5:]] = Counter(json.dumps(d, sort_keys=True) for _, d in m.json(topic))
    assert got == want  # cantools' decoding of the same frames, every one
    times = [by_line[n][0] for n in range(1, len(lines) + 1)]
    # the sim time is a non-decreasing function of candump's clock (whose own stamps step back
    # by up to a few ms between some frames in the QEMU guest), inside the trial
    by_wall = [t for _, t in sorted((by_line[n][1]["wall_time_s"], by_line[n][0])
                                    for n in range(1, len(lines) + 1))]
    assert by_wall == sorted(by_wall) and 0 <= min(times) and max(times) <= 0.6e9 + 1


@pytest.mark.vcan
def test_vcan_trial_can_alignment_and_lcm_channels(vcan_trial):
    out, m = vcan_trial
    log = lcm_log(out / "trial.lcmlog")
    lcm_counts = Counter(ch for ch, _, _ in log)
    lcm_topics = {t: n for t, n in m.counts.items()
                  if t not in VIEWER_TOPICS and not t.startswith("/can/")}
    assert lcm_topics == dict(lcm_counts)  # lcm-logger's own LCM_SELF_TEST included (raw)
    a = json.loads(m.metadata["wallbrace"]["can_alignment"])
    print("CAN alignment:", a)
    # the planner's frames at their cycle's exact sim time, the boards' inside their cycle
    assert a["master_frames"] == a["master_frames_counted"] > 0
    assert abs(a["offset_ms"]) < 0.1 and a["jitter_ms"] < 0.1 and a["max_abs_ms"] < 0.5
    assert a["board_frames_in_their_cycle"] == 1.0
    raw = [d for t, d in m.json("LCM_SELF_TEST")] if "LCM_SELF_TEST" in m.schemas else []
    for d in raw:  # a type we do not have: its bytes as logged
        assert base64.b64decode(d["data"])[:8].hex() == d["fingerprint"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["viewers"]["mcap"] == "trial.mcap" and summary["viewers"]["can"]
    assert "## Viewers" in (out / "report.md").read_text()


def viewer_readable(schema: dict, path: str) -> None:
    """The rules of the MCAP viewers' JSON Schema reader (Foxglove's and Lichtblick's
    parseJsonSchema): an object's properties each with one "type" string of boolean, string,
    number, integer, object or array; an array's items a boolean, string, number, integer or
    object (no array of arrays); anything else throws there and loses the whole topic."""
    assert schema.get("type") == "object" and isinstance(schema.get("properties"), dict), path
    for name, f in schema["properties"].items():
        where = f"{path}.{name}"
        assert isinstance(f.get("type"), str), where
        assert f["type"] in ("boolean", "string", "number", "integer", "object", "array"), where
        if f["type"] == "object":
            viewer_readable(f, where)
        elif f["type"] == "array":
            it = f["items"]
            assert isinstance(it.get("type"), str) and it["type"] in (
                "boolean", "string", "number", "integer", "object"), where
            if it["type"] == "object":
                viewer_readable(it, where + "[]")


def test_every_schema_is_readable_by_the_mcap_viewers():
    """Whatever the .lcm files hold (a field added later included), and the DBC's messages."""
    import cantools

    from tools.trial import can_timeline, export_mcap

    types = lcm_jsonschema.load_types()
    assert len(types) >= 7
    for name, st in types.items():
        viewer_readable(lcm_jsonschema.schema(st, types), name)
    db = cantools.database.load_file(str(can_timeline.DBC))
    for m in db.messages:
        viewer_readable(can_timeline.message_schema(m), m.name)
    for name, sch in (("raw", export_mcap.RAW_SCHEMA), ("string", export_mcap.STRING_SCHEMA),
                      ("frame", can_timeline.FRAME_SCHEMA)):
        viewer_readable(sch, name)


def test_the_generator_reads_the_lcm_language(tmp_path):
    """Multi-dimensional and variable arrays, a struct-typed member, constants and comments,
    and a clear error naming the file and line."""
    (tmp_path / "a.lcm").write_text(
        "// a test type\npackage p;\nstruct a_t {\n  const int32_t N = 2, M = 3;\n"
        "  int32_t n;  // how many\n  double x[n][3];  /* c */ b_t b;\n  string s[2];\n}\n")
    (tmp_path / "b.lcm").write_text("package p;\nstruct b_t { boolean f; int8_t k; }\n")
    types = lcm_jsonschema.load_types(tmp_path)
    a = types["p.a_t"]
    assert [(m.name, m.type, m.dims) for m in a.members] == [
        ("n", "int32_t", []), ("x", "double", ["n", 3]), ("b", "p.b_t", []),
        ("s", "string", [2])]
    assert a.constants == {"N": {"type": "int32_t", "value": "2"},
                           "M": {"type": "int32_t", "value": "3"}}
    assert a.members[0].description == "how many" and a.description == "a test type"
    sch = lcm_jsonschema.schema(a, types)
    viewer_readable(sch, "p.a_t")
    import jsonschema
    from types import SimpleNamespace

    msg = SimpleNamespace(n=2, x=[[1.0, 2.0, float("nan")], [4.0, 5.0, 6.0]],
                          b=SimpleNamespace(f=True, k=-3), s=["u", "v"])
    enc = lcm_jsonschema.JsonEncoder(types)
    js = enc.encode(msg, a)
    assert js == {"n": 2, "x": [{"row": [1.0, 2.0, None]}, {"row": [4.0, 5.0, 6.0]}],
                  "b": {"f": True, "k": -3}, "s": ["u", "v"]}
    assert enc.nonfinite == {"p.a_t.x": 1}
    js["x"][0]["row"][2] = 3.0
    jsonschema.validate(js, sch)
    (tmp_path / "c.lcm").write_text("package p;\nstruct c_t {\n  double d[2]\n}\n")
    with pytest.raises(lcm_jsonschema.LcmSyntaxError, match=r"c\.lcm:4: expected ',' or ';'"):
        lcm_jsonschema.load_types(tmp_path)
