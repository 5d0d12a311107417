"""tools/flash's errors that need no bus: usage, a file that is not a valid image (exit 1), an
interface that cannot be opened (exit 2), nothing left behind. The board-side errors (3, 4, 5,
6) are checked over vcan by test_flash_vcan.py."""
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(os.environ.get("WB_ROOT", Path(__file__).resolve().parents[2]))
FW = Path(os.environ.get("WALLBRACE_FW_BUILD", ROOT / "build" / "firmware"))
FLASH = ROOT / "tools" / "flash"


def flash(*args):
    return subprocess.run([sys.executable, str(FLASH), *args], capture_output=True, text=True,
                          timeout=60)


def test_help_names_every_exit_status():
    r = flash("--help")
    assert r.returncode == 0
    for code in range(8):
        assert f"\n  {code}  " in r.stdout


def test_usage_errors_exit_1():
    r = flash("--node", "9", "--bus", "vcan0", "x.bin")
    assert r.returncode == 1 and "--node" in r.stderr
    r = flash("--node", "1", "x.bin")
    assert r.returncode == 1 and "--bus" in r.stderr
    r = flash("--node", "1", "--bus", "vcan0", "--window", "0", "x.bin")
    assert r.returncode == 1 and "--window" in r.stderr


def test_bad_image_files_exit_1(tmp_path):
    r = flash("--node", "1", "--bus", "vcan0", str(tmp_path / "missing.bin"))
    assert r.returncode == 1 and "no such file" in r.stderr
    junk = tmp_path / "junk.bin"
    junk.write_bytes(bytes(range(256)) * 8)
    r = flash("--node", "1", "--bus", "vcan0", str(junk))
    assert r.returncode == 1 and "bad magic" in r.stderr
    img = FW / "images" / "stm32f446-float.bin"
    if img.exists():
        bad = bytearray(img.read_bytes())
        bad[5000] ^= 0x01
        p = tmp_path / "damaged.bin"
        p.write_bytes(bad)
        r = flash("--node", "1", "--bus", "vcan0", str(p))
        assert r.returncode == 1 and "CRC mismatch" in r.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == sorted(
        ["junk.bin"] + (["damaged.bin"] if img.exists() else []))


def test_interface_that_cannot_be_opened_exits_2(tmp_path):
    img = FW / "images" / "stm32f205-fixed.bin"
    if not img.exists():
        import pytest
        pytest.skip("needs make firmware")
    out = tmp_path / "r.json"
    r = flash("--node", "1", "--bus", "nosuchcan7", "--json", str(out), str(img))
    assert r.returncode == 2 and "cannot open CAN interface nosuchcan7" in r.stderr
    assert not out.exists()  # nothing written before the bus was open
