"""wb-sim over real SocketCAN against wb-sim in-process: the same 1 s scenario (standing, a 30 N
push at 0.5 s) once with the firmware boards in-process and once with four armjoint-board
processes on vcan0/vcan1 inside tools/vcan/vcan-run (a QEMU guest where the kernel has no CAN,
natively elsewhere). Lockstep makes the run independent of speed and transport: the two
trajectory files must be byte-identical.
"""
import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("WB_ROOT", Path(__file__).resolve().parents[2]))
BUILD = Path(os.environ.get("WB_HOST_BUILD", ROOT / "build" / "host"))
SCENARIO = ["--duration", "1", "--push-force", "30", "--push-start", "0.5",
            "--push-duration", "0.2"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("simvcan")
    wb_sim = BUILD / "bin" / "wb-sim"
    if not wb_sim.exists():
        pytest.skip(f"{wb_sim} not built")
    inproc = subprocess.run([str(wb_sim), *SCENARIO, "--trajectory", str(out / "inproc.csv")],
                            capture_output=True, text=True, timeout=300)
    vcan = subprocess.run([str(ROOT / "tools" / "vcan" / "vcan-run"), "--timeout", "600", "--",
                           str(ROOT / "tests" / "sim" / "run_sim_vcan.sh"), str(out / "vcan"),
                           str(BUILD / "bin"), *SCENARIO,
                           "--trajectory", str(out / "vcan.csv")],
                          capture_output=True, text=True, timeout=900)
    return out, inproc, vcan


def test_both_runs_succeed(runs):
    out, inproc, vcan = runs
    assert inproc.returncode == 0, inproc.stderr
    log = (out / "vcan" / "wb-sim.log").read_text() if (out / "vcan" / "wb-sim.log").exists() else ""
    assert vcan.returncode == 0, f"vcan-run ({vcan.returncode}):\n{vcan.stderr}\n{log}"
    a = json.loads(inproc.stdout)
    b = json.loads((out / "vcan" / "wb-sim.json").read_text())
    assert a["transport"] == "inproc" and b["transport"] == "vcan"
    assert a["board_states"] == [2, 2, 2, 2] and b["board_states"] == [2, 2, 2, 2]
    assert not a["fallen"] and not b["fallen"]
    for n in range(1, 5):
        stats = json.loads((out / "vcan" / f"board{n}.json").read_text())
        assert stats["ticks"] == 1000
        assert stats["rejected"] == 0


def test_trajectories_identical(runs):
    out, _, _ = runs
    a = (out / "inproc.csv").read_bytes()
    b = (out / "vcan.csv").read_bytes()
    assert a.count(b"\n") == 102  # header + t = 0, 0.01, ..., 1.00
    if a != b:
        la, lb = a.decode().splitlines(), b.decode().splitlines()
        first = next(i for i, (x, y) in enumerate(zip(la, lb)) if x != y)
        pytest.fail(f"trajectories differ from line {first + 1}:\n{la[first]}\n{lb[first]}")
