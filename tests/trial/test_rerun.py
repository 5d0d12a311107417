"""trial.rrd (tools/trial/export_rerun.py): `rerun rrd verify` passes; its chunks (read back with
`rerun rrd print`) hold the URDF's shapes, a transform per joint and the pelvis pose for every
WB_STATE, the wall, the forces, the targets and ellipses, the paper's time series and the events,
all on the one `sim_time` timeline, and the default blueprint; the converter's command line; the
4 s trial within 10 s; the live stream (`--live`, what `make hil VIEW=1` starts) of a replayed
trial log, saved and verified."""
from __future__ import annotations

import re
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

import pytest
from trial_helpers import ROOT, timed

sys.path.insert(0, str(ROOT))
from tools.trial import urdf_scene  # noqa: E402

RERUN = Path(sys.executable).parent / "rerun"
CHUNK = re.compile(r"^Chunk\(\S+\) with (\d+) rows \([^)]*\) - (\S+) - data columns: \[(.*)\]$")


def rrd_rows(path: Path) -> dict[str, Counter]:
    """Per entity path, rows per archetype, from `rerun rrd print`."""
    r = subprocess.run([str(RERUN), "rrd", "print", str(path)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    out: dict[str, Counter] = {}
    for line in r.stdout.splitlines():
        m = CHUNK.match(line.strip())
        if m:
            for arch in {c.split(":")[0] for c in m.group(3).split()}:
                out.setdefault(m.group(2), Counter())[arch] += int(m.group(1))
    return out


def verify(path: Path) -> None:
    r = subprocess.run([str(RERUN), "rrd", "verify", str(path)], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0 and "verified without error" in r.stdout + r.stderr, \
        (r.stdout + r.stderr)[-2000:]


def lcm_counts(log: Path) -> Counter:
    import lcm

    return Counter(e.channel for e in lcm.EventLog(str(log), "r"))


@pytest.fixture(scope="module")
def rows(viewer_trial):
    return rrd_rows(viewer_trial / "trial.rrd")


def test_rrd_verify_passes(viewer_trial):
    verify(viewer_trial / "trial.rrd")


def test_the_robot_moves_through_the_urdf_on_every_state(rows, viewer_trial):
    n = lcm_counts(viewer_trial / "trial.lcmlog")["WB_STATE"]
    robot = urdf_scene.Robot()
    assert rows["/transforms/pelvis"]["Transform3D"] == n
    for j in robot.joints:
        if j.type != "fixed":
            assert rows[f"/transforms/{j.name}"]["Transform3D"] == n, j.name
    shapes = {p for p in rows if p.startswith("/world/COMAN/visual_geometries/")}
    assert len(shapes) == len(robot.shapes())  # every drawn shape, from the URDF loader
    assert rows["/world/contact_forces"]["Arrows3D"] == n


def test_scene_series_and_events(rows, viewer_trial):
    c = lcm_counts(viewer_trial / "trial.lcmlog")
    assert rows["/world/wall"]["Boxes3D"] == 1 and rows["/world/floor"]["Boxes3D"] == 1
    for arm in ("right", "left"):
        assert rows[f"/world/targets/{arm}"]["Points3D"] == c["WB_PLAN"] // 2
        assert rows[f"/world/stiffness/{arm}"]["LineStrips3D"] > 10
        assert rows[f"/plots/alpha/{arm}"]["Scalars"] == c["WB_ALPHA"] // 2
        for joint in ("shoulder", "elbow"):
            assert rows[f"/plots/k_qi/{arm}_{joint}"]["Scalars"] == c["WB_ALPHA"] // 2
        for comp in ("normal", "tangential"):
            assert rows[f"/plots/hand_force/{arm}_{comp}"]["Scalars"] == c["WB_STATE"]
    for s in ("pelvis", "torso"):
        assert rows[f"/plots/pitch/{s}"]["Scalars"] == c["WB_STATE"]
    assert rows["/plots/pitch/lean"]["Scalars"] == c["WB_PLANNER"]
    assert rows["/events"]["TextLog"] == c["WB_EVENT"] + c["WB_SIM_EVENT"] + c["WB_PUSH"]


def test_one_timeline_and_a_default_blueprint(viewer_trial):
    r = subprocess.run([str(RERUN), "rrd", "print", "-vv", str(viewer_trial / "trial.rrd")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0
    indexes = set()
    for chunk in r.stdout.split("\nChunk(")[1:]:
        names = set(re.findall(r"index_name: (\w+)", chunk))
        if "blueprint" not in names:  # the recording's chunks (the blueprint has its own)
            indexes |= names
    assert indexes == {"sim_time"}  # no wall-clock log_time or log_tick beside it
    assert "make_default: true" in r.stdout  # the blueprint is the recording's default
    # its views: the 3-D view (with its eye), four plots, the text log; the time panel on sim_time
    views = re.findall(r" - /view/[0-9a-f-]+ - \n", r.stdout)
    assert len(views) == 6, len(views)
    assert "EyeControls3D:look_target" in r.stdout and "TimePanelBlueprint:timeline" in r.stdout


def cli(*a, timeout=300):
    return subprocess.run([sys.executable, "-m", "tools.trial.export_rerun", *map(str, a)],
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def test_converter_command_line(viewer_trial, tmp_path):
    r = cli("--help")
    assert r.returncode == 0 and "trial.rrd" in r.stdout and "--live" in r.stdout
    assert cli(viewer_trial).returncode == 2  # trial.rrd exists, no --force
    r = cli(tmp_path / "none")
    assert r.returncode == 1 and "none" in r.stderr
    r = cli(viewer_trial, "--live", "udpm://239.255.76.67:7667?ttl=0")
    assert r.returncode == 2 and "--live takes no LOG" in r.stderr


def test_export_of_the_4_s_trial_takes_at_most_10_s(viewer_trial, tmp_path):
    r, cpu, wall = timed([sys.executable, "-m", "tools.trial.export_rerun", str(viewer_trial),
                          "--out", str(tmp_path / "t.rrd"), "--quiet"])
    assert r.returncode == 0, r.stderr
    print(f"export_rerun of the 4 s paper trial: {cpu:.1f} s CPU, {wall:.1f} s wall")
    assert cpu <= 10.0
    verify(tmp_path / "t.rrd")


def test_live_stream_of_a_running_trial(viewer_trial, tmp_path):
    """The trial's log replayed at its own pace on a private LCM port, streamed by --live into
    an .rrd: it ends with the trial's end event, verifies, and holds the robot's motion (UDP
    multicast may drop a few datagrams on a loaded machine: most states must arrive)."""
    import signal

    from tools.trial import runner

    url = runner.lcm_url(runner.free_port())  # a trial's URL: its port and receive buffer
    ready, out = tmp_path / "ready", tmp_path / "live.rrd"
    p = subprocess.Popen([sys.executable, "-m", "tools.trial.export_rerun", "--live", url,
                          "--save", str(out), "--ready-file", str(ready)], cwd=ROOT,
                         stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not ready.exists():
            assert p.poll() is None and time.monotonic() < deadline, p.stderr.read()
            time.sleep(0.1)
        r = subprocess.run([str(ROOT / "tools" / "replay.sh"), "--url", url,
                            str(viewer_trial)], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        try:
            p.wait(timeout=30)  # the end event stops it ...
        except subprocess.TimeoutExpired:  # ... unless UDP dropped it: then as the runner does
            p.send_signal(signal.SIGTERM)
            p.wait(timeout=180)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 0, p.stderr.read()
    verify(out)
    rows = rrd_rows(out)
    n = lcm_counts(viewer_trial / "trial.lcmlog")["WB_STATE"]
    got = rows["/transforms/pelvis"]["Transform3D"]
    print(f"live: {got} of {n} states streamed")
    assert got >= 0.5 * n
    assert rows["/world/wall"]["Boxes3D"] == 1
