"""The walls of a log (issue 21: walls at any yaw, extra walls; tools/trial/walls.py): a scripted
log whose WB_CONFIG has a yawed primary wall and two extra walls gives series.Trial.walls with
each wall's values and its plane n . p = d in the world (the simulation's definition
n_h . (p - O) = distance + incline (p_z - O_z), O the first state's shoulder midpoint); the
viewers' wall slabs have their face on that plane at the wall's yaw (MCAP ids wall, wall_1 ..);
a log written before the change (the old trial_config_t fingerprint) is refused with a clear
error naming the reason, by the reader and by the analysis CLI (exit 1, no traceback)."""
import math
import subprocess
import sys
from pathlib import Path

import lcm
import numpy as np
import pytest

from tools.trial import lcmtypes, series, urdf_scene  # noqa: E402
from tools.trial.export_mcap import static_entities  # noqa: E402
from tools.trial.logread import OUTDATED_FINGERPRINTS, LogUnreadable, read_log  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SHOULDERS = {"r_shoulder": [0.01, -0.12, 0.80], "l_shoulder": [0.03, 0.10, 0.82]}
O = 0.5 * (np.array(SHOULDERS["r_shoulder"]) + np.array(SHOULDERS["l_shoulder"]))
YAW0 = math.radians(30)
EXTRA = [[0.25, math.radians(90), 0.0, 0.4], [0.6, -3.0, -0.1, 0.8]]


@pytest.fixture(scope="module")
def wb(lcm_types):
    return lcmtypes.load()


def config_msg(wb):
    c = wb.trial_config_t()
    c.config_text = "[wall]\nenabled = true\n"
    c.wall_distance, c.wall_incline, c.wall_friction, c.wall_yaw = 0.3, 0.2, 0.8, YAW0
    c.num_extra_walls, c.extra_walls = len(EXTRA), [list(r) for r in EXTRA]
    c.step, c.duration = 0.001, 0.01
    return c


def state_msg(wb, i):
    s = wb.robot_state_t()
    s.seq, s.utime = i, i * 2000
    s.num_points, s.point_names = 2, list(SHOULDERS)
    s.points = [list(v) for v in SHOULDERS.values()]
    return s


def write(path, wb, config_bytes=None):
    log = lcm.EventLog(str(path), "w", overwrite=True)
    log.write_event(1_700_000_000_000_000, "WB_CONFIG",
                    config_bytes if config_bytes is not None else config_msg(wb).encode())
    for i in range(3):
        log.write_event(1_700_000_000_000_000 + i * 2000, "WB_STATE", state_msg(wb, i).encode())
    log.close()
    return path


def test_series_lists_every_wall_with_its_plane(tmp_path, wb):
    tr = series.load(write(tmp_path / "walls.lcmlog", wb))
    assert [w["name"] for w in tr.walls] == ["wall", "extra_walls[0]", "extra_walls[1]"]
    rows = [[0.3, YAW0, 0.2, 0.8]] + EXTRA
    for w, (dist, yaw, mu, fr) in zip(tr.walls, rows):
        assert (w["distance"], w["yaw"], w["incline"], w["friction"]) == (dist, yaw, mu, fr)
        n, d = np.array(w["n"]), w["d"]
        nh = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        assert np.linalg.norm(n) == pytest.approx(1.0, abs=1e-15)
        assert n @ nh == pytest.approx(-1 / math.hypot(1, mu), abs=1e-15)  # toward the robot
        # points of the definition lie on n . p = d: O + distance n_h, and one 0.5 m up the wall
        for z in (0.0, 0.5):
            p = O + (dist + mu * z) * nh + np.array([0.0, 0.0, z])
            assert n @ p == pytest.approx(d, abs=1e-12)
        assert w["present"] is True
    # the primary wall at yaw 30 deg: normal (-cos 30, -sin 30, mu) / |.|
    assert tr.walls[0]["n"] == pytest.approx(
        list(np.array([-math.cos(YAW0), -math.sin(YAW0), 0.2]) / math.hypot(1, 0.2)), abs=1e-15)


def face_and_axes(c, q, size):
    """The slab's face toward the robot (centre) and its local axes in the world."""
    x, y, z, w = q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return np.asarray(c) - r[:, 0] * 0.5 * size[0], r  # x points away from the robot


@pytest.mark.parametrize("row", [[0.3, YAW0, 0.2, 0.8]] + EXTRA + [[0.35, 0.0, 0.25, 0.8]])
def test_a_walls_slab_has_its_face_on_the_plane_at_its_yaw(row):
    dist, yaw, mu, fr = row
    w = urdf_scene.Wall(dist, mu, fr, O, yaw=yaw)
    c, q, size = w.box()
    face, r = face_and_axes(c, q, size)
    n, d = w.plane.normal, w.plane.offset
    assert r[:, 0] == pytest.approx(-n, abs=1e-12)  # the slab's thickness across the wall
    assert r[:, 1] @ n == pytest.approx(0.0, abs=1e-12)
    assert r[2, 1] == pytest.approx(0.0, abs=1e-12)  # its width horizontal, along the wall
    for a in (-0.5, 0.5):  # the face's corners lie on the plane
        for b in (-0.5, 0.5):
            p = face + a * size[1] * r[:, 1] + b * size[2] * r[:, 2]
            assert n @ p == pytest.approx(d, abs=1e-12)
    assert float(w.metadata()["yaw_rad"]) == yaw


def entity_ids(entities) -> list[str]:
    """The ids of foxglove SceneEntity objects, decoded as a viewer reads them (protobuf)."""
    from mcap.records import Schema
    from mcap_protobuf.decoder import DecoderFactory

    s = entities[0].get_schema()
    dec = DecoderFactory().decoder_for("protobuf", Schema(id=1, name=s.name, encoding=s.encoding,
                                                          data=s.data))
    return [dec(e.encode()).id for e in entities]


def test_the_scene_has_every_wall(wb):
    walls = urdf_scene.walls_of(config_msg(wb), state_msg(wb, 0))
    assert [w.index for w in walls] == [0, 1, 2]
    assert [w.yaw for w in walls] == [YAW0] + [r[1] for r in EXTRA]
    assert entity_ids(static_entities(walls, 0.0)) == ["floor", "wall", "wall_1", "wall_2"]
    walls[0].present = False  # no primary wall: the extra ones stay
    assert entity_ids(static_entities(walls, 0.0)) == ["floor", "wall_1", "wall_2"]


def old_config_bytes(wb) -> bytes:
    """WB_CONFIG as wb-sim wrote it before the walls change: the old fingerprint and the fields
    up to num_pushes (the new message without wall_yaw, num_extra_walls and its rows)."""
    c = config_msg(wb)
    c.num_extra_walls, c.extra_walls = 0, []
    new = c.encode()
    old_fp = next(iter(OUTDATED_FINGERPRINTS["WB_CONFIG"]))
    return old_fp + new[8:-12]  # wall_yaw (8 bytes) and num_extra_walls (4) at the end


def test_a_log_from_before_the_walls_is_refused_clearly(tmp_path, wb):
    p = write(tmp_path / "old.lcmlog", wb, old_config_bytes(wb))
    with pytest.raises(LogUnreadable) as e:
        read_log(p)
    msg = str(e.value)
    assert str(p) in msg and "WB_CONFIG" in msg and "before the walls" in msg
    assert "written by an older wb-sim" in msg
    r = subprocess.run([sys.executable, "-m", "tools.trial.analyze", str(p)], cwd=ROOT,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 1
    assert "before the walls" in r.stderr and "Traceback" not in r.stderr


def test_a_damaged_config_is_still_damage_not_an_old_log(tmp_path, wb):
    """Another fingerprint (a flipped byte) is an undecodable event, as before."""
    bad = bytearray(config_msg(wb).encode())
    bad[0] ^= 0xFF
    log = read_log(write(tmp_path / "bad.lcmlog", wb, bytes(bad)))
    assert log.undecodable == {"WB_CONFIG": 1} and not log.outdated
