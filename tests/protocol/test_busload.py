"""Robot-bus load of four boards at the DBC's rates stays within the 40% goal."""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(os.environ.get("WB_ROOT", Path(__file__).resolve().parents[2]))


def test_four_boards_under_40_percent():
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "can_busload.py"), "--json"],
                         capture_output=True, text=True, check=True)
    r = json.loads(out.stdout)
    # 4 x (setpoint 100/s + 2 telemetry 200/s + heartbeat 10/s) + 2 alpha 200/s
    assert abs(r["frames_per_s"] - (4 * (100 + 400 + 10) + 400)) < 1e-6
    assert 0.25 < r["load"] <= 0.40


def test_frame_bits_worst_case():
    sys.path.insert(0, str(ROOT / "tools"))
    from can_busload import frame_bits
    assert frame_bits(8) == 47 + 64 + 24  # 135 bits: the textbook worst case for 8 bytes
    assert frame_bits(0) == 47 + 8
