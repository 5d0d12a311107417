"""Processor-in-the-loop: the board firmware on the emulated Cortex-M3/M4F (QEMU) in the trial
lockstep, against the same trial with the boards on the host.

- The port rejects and counts malformed SLCAN (on the target, both images): one BEL per bad
  line, the classes counted, valid frames around them still handled.
- The fixed-point PIL trial (Cortex-M3) equals the trial with the host twin boards
  (wb-pil-board-fixed: the same C, compiled for x86-64): every state the simulation publishes
  byte for byte, and the summary numbers.
- The float PIL trial (Cortex-M4F) equals the in-process float trial (the boards inside wb-sim)
  the same way. Bit for bit, not within a tolerance: the firmware builds with -std=c11, where GCC
  does not contract a*b+c into an FMA (-ffp-contract=off is the ISO default), the host x86-64
  build has no FMA to contract into, and both compute in IEEE single precision.

Trials are 1 s of the paper scenario: the push at 0.5 s, the trigger at 0.81 s and the arms at
the wall at 0.93 s are inside it, so the boards go DISABLED -> ENABLED and run setpoints.
Needs `make firmware` (the PIL images) and the host build (WB_HOST_BUILD).
"""
import collections
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("WB_ROOT", Path(__file__).resolve().parents[2]))
sys.path.insert(0, str(ROOT))
HOST_BUILD = Path(os.environ.get("WB_HOST_BUILD", ROOT / "build" / "host"))
os.environ.setdefault("WB_BIN", str(HOST_BUILD / "bin"))

from tools.trial import config, pil, runner  # noqa: E402

DURATION_S = 1.0
# wall-clock figures, the only ones that may differ between two runs of one trial
WALL_KEYS = {"solve_time_us", "realtime_factor", "transport"}


def trial_cfg(backend: str) -> dict:
    cfg = config.load(str(ROOT / "tools" / "scenarios" / "paper.toml"))
    cfg["trial"]["duration_s"] = DURATION_S
    cfg["trial"]["backend"] = backend
    cfg["push"] = [p for p in cfg["push"] if p["start_s"] < DURATION_S]  # the first push only
    return cfg


def prepared(tmp: Path, name: str, cfg: dict) -> Path:
    out = tmp / name
    out.mkdir()
    (out / "config.toml").write_text(config.to_toml(cfg))
    return out


def strip_wall(x):
    if isinstance(x, dict):
        return {k: strip_wall(v) for k, v in x.items() if k not in WALL_KEYS}
    if isinstance(x, list):
        return [strip_wall(v) for v in x]
    return x


def messages(log: Path) -> dict:
    import lcm
    d = collections.defaultdict(list)
    for e in lcm.EventLog(str(log), "r"):
        d[e.channel].append(e.data)
    return d


def assert_same_trial(a: Path, b: Path, part_a: dict, part_b: dict) -> None:
    # the simulation's published state, every message, and the boards' command stream
    ma, mb = messages(a / runner.LOG_NAME), messages(b / runner.LOG_NAME)
    for ch in ("WB_STATE", "WB_ALPHA", "WB_PLANNER"):
        assert len(ma[ch]) > 100, f"{ch}: only {len(ma[ch])} messages"
        assert len(ma[ch]) == len(mb[ch]), ch
        first = next((i for i, (x, y) in enumerate(zip(ma[ch], mb[ch])) if x != y), None)
        assert first is None, f"{ch}: message {first} of {len(ma[ch])} differs"
    sa = {k: v for k, v in part_a.items() if k != "pil"}
    sb = {k: v for k, v in part_b.items() if k != "pil"}
    assert strip_wall(sa) == strip_wall(sb)


@pytest.fixture(scope="module", autouse=True)
def need_images():
    for backend in ("fixed", "float"):
        why = pil.missing(backend) or pil.missing(backend, "host")
        if why:
            pytest.fail(why)


def board_counters(part: dict) -> dict:
    """The boards' own counters of a PIL run, without the instruction counts."""
    return {n: {k: v for k, v in d["board"].items() if not k.startswith("insn")}
            for n, d in part["pil"]["nodes"].items()}


def test_fixed_pil_equals_host_twin(tmp_path):
    cfg = trial_cfg("fixed")
    t0 = time.monotonic()
    q = pil.run_pil(cfg, prepared(tmp_path, "qemu", cfg), boards="qemu")
    t_qemu = time.monotonic() - t0
    h = pil.run_pil(cfg, prepared(tmp_path, "host", cfg), boards="host")
    assert_same_trial(tmp_path / "qemu", tmp_path / "host", q, h)
    assert board_counters(q) == board_counters(h)
    for n, d in q["pil"]["nodes"].items():
        b = d["board"]
        assert b["ticks"] == 1000 and b["state"] == 2, (n, b)  # ENABLED at the end
        assert b["accepted"] > 50 and b["rejected"] == 0 and b["slcan_rejected"] == 0, (n, b)
        assert d["bridge"]["bad_lines"] == 0 and d["bridge"]["board_errors"] == 0
        # the Cortex-M3's cost of a tick (robot frames, fixed-point step, telemetry, UART)
        assert 1000 < b["insn_per_tick"] < 20000, (n, b)
    print(f"fixed PIL (4 x QEMU mps2-an385): {DURATION_S} s simulated in {t_qemu:.1f} s wall")


def test_float_pil_equals_inproc(tmp_path):
    cfg = trial_cfg("float")
    q = pil.run_pil(cfg, prepared(tmp_path, "qemu", cfg), boards="qemu")
    i = runner.run_inside(cfg, prepared(tmp_path, "inproc", cfg), "inproc")
    assert_same_trial(tmp_path / "qemu", tmp_path / "inproc", q, i)
    assert q["pil"]["target"].startswith("mps2-an386")
    assert all(d["board"]["ticks"] == 1000 for d in q["pil"]["nodes"].values())


BAD_LINES = [b"t12G0\r", b"t8000\r", b"t1239\r", b"t123200\r", b"junk\r", b"T000001230\r",
             b"t" + b"0" * 40 + b"\r", b"S6\r"]  # S while open: refused too


@pytest.mark.parametrize("backend", ["fixed", "float"])
def test_port_rejects_malformed_slcan(tmp_path, backend):
    sock = tmp_path / "b.sock"
    if len(str(sock)) > 100:
        sock = Path("/tmp") / f"wb-pil-test-{os.getpid()}-{backend}.sock"
    p = subprocess.Popen(pil.qemu_command(backend, 3, sock), stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 20
        while not sock.exists():
            assert p.poll() is None and time.monotonic() < deadline, p.stderr.read()
            time.sleep(0.02)
        s = socket.socket(socket.AF_UNIX)
        s.connect(str(sock))
        s.settimeout(10)
        got = b""
        s.sendall(b"t0430\r")  # before "O": refused (closed)
        s.sendall(b"O\r")
        while got.count(b"\r") < 1:
            got += s.recv(100)
        # a robot frame of another node (filtered), the bad lines, then a valid SENSOR frame of
        # node 3: the board still ticks and answers with its ACTUATOR frame
        s.sendall(b"t0310\r" + b"".join(BAD_LINES) + b"t0438" + b"00" * 8 + b"\r")
        while b"t053" not in got or not got.endswith(b"\r"):
            got += s.recv(100)
        s.sendall(b"C\r")
        _, err = p.communicate(timeout=20)  # QEMU exits after acknowledging "C"
        s.settimeout(0.5)
        try:
            while chunk := s.recv(100):
                got += chunk
        except (socket.timeout, ConnectionError):
            pass
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
        if sock.exists():
            sock.unlink()
    assert p.returncode == 0, err
    stats = pil.parse_console(err)
    assert stats is not None, err
    bad = len(BAD_LINES) + 1  # and the frame before "O"
    assert got.count(b"\a") == bad
    assert stats["slcan_rejected"] == bad
    assert stats["filtered"] == 1
    assert stats["ticks"] == 1
    assert stats["slcan_frames"] == 2  # the other node's frame and the SENSOR frame


def test_board_dying_mid_trial_is_named(tmp_path, monkeypatch):
    """A QEMU board that dies during the trial (here SIGTERM after 2 s of wall time, the trial
    being under way) is named, every other component is stopped, the logs are kept."""
    real = pil.qemu_command

    def dying(backend, node, sock):
        argv = real(backend, node, sock)
        return ["timeout", "2", *argv] if node == 2 else argv

    monkeypatch.setattr(pil, "qemu_command", dying)
    cfg = trial_cfg("float")
    cfg["trial"]["duration_s"] = 20.0  # far longer than the board lives
    out = prepared(tmp_path, "dies", cfg)
    stopped: list = []
    with pytest.raises(runner.TrialError) as e:
        pil.run_pil(cfg, out, stopped=stopped)
    msg = str(e.value)
    print(f"the runner said: {msg}")
    assert "board node 2 (QEMU mps2-an386)" in msg or "board 2 (PIL socket" in msg, msg
    names = dict(stopped)
    assert set(names) == {f"board node {n} (QEMU mps2-an386)" for n in (1, 2, 3, 4)} | {"wb-sim"}
    assert "still running" not in names.values(), names
    assert (out / "logs" / "board2.log").exists() and (out / "logs" / "wb-sim.log").exists()


def test_run_cli_pil_writes_the_pil_summary(tmp_path):
    """tools.trial.run --transport pil end to end: the trial folder's summary.json says pil and
    carries every board's counters (0.3 s, no push: the hook lines, not the physics)."""
    import json
    conf = tmp_path / "short.toml"
    conf.write_text('[trial]\nname = "pil-short"\nduration_s = 0.3\nbackend = "fixed"\n')
    out = tmp_path / "trial"
    env = dict(os.environ, WB_BIN=str(HOST_BUILD / "bin"), WB_FW_BUILD=str(pil.fw_build()))
    r = subprocess.run([sys.executable, "-m", "tools.trial.run", str(conf), "--transport", "pil",
                        "--out", str(out), "--no-report", "--quiet"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["transport"] == "pil" and s["error"] is None and s["fell"] is False
    assert s["pil"]["target"] == "mps2-an385 (m3-fixed)"
    for n in ("1", "2", "3", "4"):
        assert s["pil"]["nodes"][n]["board"]["ticks"] == 300
        assert s["pil"]["nodes"][n]["bridge"]["bad_lines"] == 0
    assert json.loads((out / "logs" / "stopped.json").read_text())  # every component listed
