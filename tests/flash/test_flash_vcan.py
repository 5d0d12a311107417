"""Flashing over CAN on vcan (tests/flash/flash_hil.py inside tools/vcan/vcan-run: a QEMU guest
on machines whose kernel has no CAN, natively elsewhere).

Checks: every check of the guest run (four boards flashed in sequence, three damaged blocks
rejected and resent, the fixed image refused by the float board, a bootloader killed halfway
through a transfer and the old image booting after the restart, the transfer repeated to the end
with `make flash`, no board answering, a damaged image refused by the board's VERIFY); here,
once more, that each board's flash file holds the image it booted byte for byte at the app slot,
and that the transfer figures are what the protocol predicts.

Needs the host build (wb-bootloader) and the firmware images (make firmware).
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("WB_ROOT", Path(__file__).resolve().parents[2]))
BUILD = Path(os.environ.get("WB_HOST_BUILD", ROOT / "build" / "host"))
FW = Path(os.environ.get("WALLBRACE_FW_BUILD", ROOT / "build" / "firmware"))
IMAGES = FW / "images"
sys.path.insert(0, str(ROOT / "tools"))
from can_busload import frame_bits  # noqa: E402


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    for need in (BUILD / "bin" / "wb-bootloader", IMAGES / "stm32f446-float.bin",
                 IMAGES / "stm32f205-fixed.bin"):
        if not need.exists():
            pytest.fail(f"{need} missing: run make firmware and make host first")
    out = tmp_path_factory.mktemp("flash")
    cmd = [str(ROOT / "tools" / "vcan" / "vcan-run"), "--timeout", "800", "--",
           sys.executable, str(ROOT / "tests" / "flash" / "flash_hil.py"), str(out),
           str(BUILD / "bin"), str(IMAGES)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    res = out / "results.json"
    results = json.loads(res.read_text()) if res.exists() else None
    return r, out, results


def test_guest_checks_pass(run):
    r, out, results = run
    assert results is not None, f"no results ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    assert results["failures"] == [], "\n".join(results["failures"]) + "\n" + r.stderr
    assert len(results["checks"]) >= 27
    assert r.returncode == 0, r.stderr


def test_flash_files_hold_the_images(run):
    _, out, results = run
    f446 = (IMAGES / "stm32f446-float.bin").read_bytes()
    f205 = (IMAGES / "stm32f205-fixed.bin").read_bytes()
    nxt = (out / "stm32f205-fixed-next.bin").read_bytes()
    want = {1: f446, 2: nxt, 3: f446, 4: f205}
    for node, img in want.items():
        flash = (out / f"node{node}.flash").read_bytes()
        assert len(flash) == (512 if node in (1, 3) else 128) * 1024
        assert flash[:0x4000] == b"\xff" * 0x4000  # the bootloader's sector never written
        assert flash[0x4000:0x4000 + len(img)] == img, f"node {node}"
        # the slot after the image is erased: nothing written past its end
        assert set(flash[0x4000 + len(img):0xC000]) <= {0xFF}


def test_transfer_figures(run):
    _, _, results = run
    for node, res in results["boards"].items():
        n = res["length"]
        blocks = (n + 3) // 4
        assert res["blocks"] == blocks
        # one data frame and one ack per block, plus one of each per resent block
        assert res["data_frames"] >= 2 * blocks
        assert res["data_frames"] <= 2 * blocks + 2 * 8 * res["retries"] + 16
        bits = res["data_frames"] * frame_bits(8)
        assert abs(res["bus_seconds_at_1mbit"] - bits / 1e6) < 1e-3
    # 16 KiB at 1 Mbit/s: 4096 blocks, 8192 frames of 135 bits (worst-case stuffing)
    assert abs(2 * 4096 * frame_bits(8) / 1e6 - 1.106) < 1e-3
    assert results["interrupted"]["killed_after_bytes"] > 4096
