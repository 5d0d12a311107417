#!/usr/bin/env python3
"""Flashing over CAN, end to end on vcan0: four Linux bootloader processes (wb-bootloader, the
firmware's bootloader core on a file-backed flash) and the host tool (tools/flash). Runs under
tools/vcan/vcan-run (test_flash_vcan.py starts it); writes OUT/results.json and copies of the
four flash files, which the pytest side checks again byte for byte.

  flash_hil.py OUT BIN_DIR FW_IMAGES

Scenarios, in one guest run (each guest boot costs seconds):
  1. all four boards flashed in sequence with the real application image of their board
     (nodes 1, 3: stm32f446re float; 2, 4: stm32f205rb fixed); node 1 with three blocks
     damaged on the wire (rejected by the board for their CRC, sent again);
  2. the fixed image offered to the float board (node 1): refused; the old image still boots;
  3. a transfer to node 2, its bootloader killed (SIGKILL) halfway; the restarted bootloader
     boots the old image; then `make flash` again, to the end;
  4. no board answering (exit 3), and an image damaged after the tool's file check refused by
     the board's VERIFY (exit 5), the old image still booting.
The tool runs in this process (importing tools/flash: its start-up under the guest's TCG costs
seconds each time), and once as the `make flash` command line.
"""
import importlib.machinery
import importlib.util
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

OUT, BIN, IMAGES = sys.argv[1], sys.argv[2], sys.argv[3]
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import fwimage  # noqa: E402

loader = importlib.machinery.SourceFileLoader("flashtool", os.path.join(ROOT, "tools", "flash"))
spec = importlib.util.spec_from_loader("flashtool", loader)
flashtool = importlib.util.module_from_spec(spec)
loader.exec_module(flashtool)

FLASH_DIR = "/run/wbflash"  # the guest's tmpfs: fast, and it outlives the killed processes
APP_OFF, STAGE_OFF = 0x4000, 0x10000  # app and staging slot offsets in the flash file
BOARDS = {1: "stm32f446re", 2: "stm32f205rb", 3: "stm32f446re", 4: "stm32f205rb"}
IMAGE_OF = {"stm32f446re": os.path.join(IMAGES, "stm32f446-float.bin"),
            "stm32f205rb": os.path.join(IMAGES, "stm32f205-fixed.bin")}
BOOT_RE = re.compile(r"booting (\S+) (\d+\.\d+\.\d+) backend (\d+), (\d+) bytes, crc 0x([0-9a-f]{8})")

results = {"checks": [], "failures": [], "seconds": {}}
T0 = time.monotonic()


def lap(name):
    """Wall time since the start, per scenario (the guest's TCG makes all of it slow)."""
    results["seconds"][name] = round(time.monotonic() - T0, 1)


def check(cond, what):
    results["checks"].append(what)
    if not cond:
        results["failures"].append(what)
        print(f"FAIL: {what}", file=sys.stderr)


def flash_file(node):
    return os.path.join(FLASH_DIR, f"node{node}.flash")


def start_bootloader(node, window_ms):
    log = open(os.path.join(OUT, f"bootloader{node}.log"), "a")
    p = subprocess.Popen([os.path.join(BIN, "wb-bootloader"), "--node", str(node), "--board",
                          BOARDS[node], "--flash", flash_file(node), "--bus", "vcan0",
                          "--window-ms", str(window_ms)],
                         stdout=subprocess.PIPE, stderr=log, text=True)
    # ready once it has printed its boot decision (the socket is bound before that)
    end = time.monotonic() + 30
    while time.monotonic() < end:
        with open(log.name) as f:
            if f.read().count(f"node {node} (") > started.get(node, 0):
                break
        time.sleep(0.05)
    started[node] = started.get(node, 0) + 1
    return p


started = {}


def boot_line(p, timeout=30):
    """The bootloader's boot line (it exits 0 after it) -> dict, or None."""
    try:
        out, _ = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()
        return None
    m = BOOT_RE.search(out or "")
    if p.returncode != 0 or not m:
        return None
    return {"board": m.group(1), "version": m.group(2), "length": int(m.group(4)),
            "crc32": int(m.group(5), 16)}


def app_slot(node, length):
    with open(flash_file(node), "rb") as f:
        f.seek(APP_OFF)
        return f.read(length)


def flash_in_process(node, image, *extra):
    args = flashtool.build_parser().parse_args(
        [image, "--node", str(node), "--bus", "vcan0", "--no-progress", "--quiet",
         "--ack-timeout", "2", *extra])
    try:
        status, res = flashtool.run(args)
        return status, res
    except flashtool.FlashError as e:
        return e.status, {"error": str(e)}


def image_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def variant(src, dst):
    """The same image as another release: patch version + 1, stamped again (new CRC)."""
    data = bytearray(image_bytes(src))
    h = fwimage.parse_header(data)
    h["fw_patch"] = (h["fw_patch"] + 1) & 0xFF
    data[fwimage.HEADER_OFFSET:fwimage.HEADER_OFFSET + fwimage.HEADER_SIZE] = \
        fwimage.pack_header(h)
    flags = h["flags"] & (fwimage.FLAG_GIT_UNKNOWN | fwimage.FLAG_GIT_DIRTY)
    h2 = fwimage.stamp_bytes(data, h["git_sha1"], flags, None, dst)
    with open(dst, "wb") as f:
        f.write(data)
    return h2["crc32"]


def main():
    shutil.rmtree(FLASH_DIR, ignore_errors=True)
    os.makedirs(FLASH_DIR)
    hdr = {b: fwimage.parse_header(image_bytes(p)) for b, p in IMAGE_OF.items()}

    # 1. all four boards in sequence; node 1 with three blocks damaged in flight
    results["boards"] = {}
    for node in (1, 2, 3, 4):
        board = BOARDS[node]
        img = image_bytes(IMAGE_OF[board])
        p = start_bootloader(node, 0)  # empty flash: stays in the bootloader
        extra = []
        if node == 1:
            extra = ["--inject-bitflip", "5", "--inject-bitflip", "1000",
                     "--inject-bitflip", "3000"]
        st, res = flash_in_process(node, IMAGE_OF[board], *extra)
        check(st == 0, f"node {node}: flashed ({res.get('error', 'ok')})")
        b = boot_line(p)
        check(b is not None and b["crc32"] == hdr[board]["crc32"] and b["board"] == board,
              f"node {node}: booted its new image ({b})")
        check(app_slot(node, len(img)) == img, f"node {node}: app slot equals the image")
        if node == 1:
            check(res.get("injected") == 3 and res.get("nak_crc") == 3,
                  f"node 1: three damaged blocks rejected for their CRC and sent again ({res})")
        results["boards"][node] = res

    lap("four boards")
    # 2. the fixed image on the float board: refused, the old one still boots
    p = start_bootloader(1, 30000)
    st, res = flash_in_process(1, IMAGE_OF["stm32f205rb"])
    check(st == 4 and "WRONG_TARGET" in res.get("error", ""),
          f"node 1: fixed image refused as WRONG_TARGET (exit {st}: {res.get('error')})")
    results["wrong_target"] = {"exit": st, **res}
    p.send_signal(signal.SIGTERM)
    p.wait()
    f446 = image_bytes(IMAGE_OF["stm32f446re"])
    check(app_slot(1, len(f446)) == f446, "node 1: old image intact after the refusal")
    b = boot_line(start_bootloader(1, 0))
    check(b is not None and b["crc32"] == hdr["stm32f446re"]["crc32"],
          f"node 1: old image boots after the refusal ({b})")

    lap("wrong target")
    # 3. kill the bootloader in the middle of a transfer, restart it, make flash to the end
    old = image_bytes(IMAGE_OF["stm32f205rb"])
    new_path = os.path.join(OUT, "stm32f205-fixed-next.bin")
    new_crc = variant(IMAGE_OF["stm32f205rb"], new_path)
    new = image_bytes(new_path)
    p = start_bootloader(2, 30000)
    # The tool in a thread of this process (its start-up costs seconds in the guest), this
    # thread watching the flash file.
    outcome = {}
    tool = threading.Thread(target=lambda: outcome.update(
        zip(("status", "result"), flash_in_process(2, new_path, "--ack-timeout", "1",
                                                   "--retries", "3"))))
    tool.start()
    # The staging slot still holds the first transfer's image: wait for its erase (the new
    # transfer's ERASE), then for the block half-way to be written again.
    h = (len(new) // 2) & ~3
    while new[h:h + 4] == b"\xff\xff\xff\xff":  # a word the image itself does not leave erased
        h += 4
    half = STAGE_OFF + h
    killed_at = None
    erased = False
    end = time.monotonic() + 120
    while time.monotonic() < end and tool.is_alive():
        with open(flash_file(2), "rb") as f:
            f.seek(half)
            word = f.read(4)
            if word == b"\xff\xff\xff\xff":
                erased = True
            elif erased:
                p.kill()  # SIGKILL: no chance to tidy anything up
                p.wait()
                killed_at = half - STAGE_OFF
                break
        time.sleep(0.02)
    tool.join(timeout=120)
    err = outcome.get("result", {}).get("error", "")
    results["interrupted"] = {"killed_after_bytes": killed_at, "exit": outcome.get("status"),
                              "error": err}
    check(killed_at is not None, "node 2: bootloader killed in the middle of the transfer")
    check(outcome.get("status") == 6 and "stopped answering" in err,
          f"node 2: the tool reports the board stopped answering (exit {outcome.get('status')}: "
          f"{err})")
    check(app_slot(2, len(old)) == old, "node 2: old image intact after the kill")
    b = boot_line(start_bootloader(2, 0))
    check(b is not None and b["crc32"] == hdr["stm32f205rb"]["crc32"],
          f"node 2: restarted bootloader boots the old image ({b})")
    # The window and the ENTER timeout leave room for make and the tool's start-up under the
    # guest's TCG on a loaded machine: with 60 s and the tool's default 5 s a CI run once saw no
    # ENTER acknowledged (the bootloader exits as soon as ENTER arrives, so a long window costs
    # nothing when all is well).
    p = start_bootloader(2, 300000)
    reflash_json = os.path.join(OUT, "reflash.json")
    env = dict(os.environ,
               FLASH_ARGS=f"--no-progress --ack-timeout 2 --enter-timeout 30 --json {reflash_json}")
    # -o setup: the set-up step ran on the host before this test; in the guest it would only
    # ask dpkg about some 40 packages again, tens of seconds under TCG.
    mk = subprocess.run(["make", "--no-print-directory", "-o", "setup", "-C", ROOT, "flash",
                         "NODE=2", f"IMAGE={new_path}", "BUS=vcan0"], env=env,
                        capture_output=True, text=True, timeout=300)
    with open(reflash_json) as f:
        res = json.load(f)
    check(mk.returncode == 0 and res.get("ok"),
          f"node 2: make flash again, to the end (exit {mk.returncode}: {mk.stderr[-500:]})")
    b = boot_line(p)
    check(b is not None and b["crc32"] == new_crc and b["version"] != "",
          f"node 2: boots the new image ({b})")
    check(app_slot(2, len(new)) == new, "node 2: app slot equals the new image")
    results["reflash"] = res

    lap("killed and repeated")
    # 4. the tool's two other board-side errors: a node nobody answers on (node 4's bootloader
    #    has booted and exited), and an image damaged after the tool's own file check (as if
    #    in flight past the frame CRCs): the board's VERIFY refuses it, the old image stays
    st, res = flash_in_process(4, IMAGE_OF["stm32f205rb"], "--enter-timeout", "1")
    check(st == 3 and "no board answering" in res.get("error", ""),
          f"node 4: no bootloader running: exit 3 ({st}: {res.get('error')})")
    bad = bytearray(f446)
    bad[9000] ^= 0x01
    real_check = flashtool.check_image
    flashtool.check_image = lambda path, use_manifest: (bytes(bad), hdr["stm32f446re"])
    p = start_bootloader(3, 30000)
    try:
        st, res = flash_in_process(3, IMAGE_OF["stm32f446re"])
    finally:
        flashtool.check_image = real_check
    check(st == 5 and "verify failed" in res.get("error", ""),
          f"node 3: damaged image refused by VERIFY: exit 5 ({st}: {res.get('error')})")
    p.send_signal(signal.SIGTERM)
    p.wait()
    b = boot_line(start_bootloader(3, 0))
    check(b is not None and b["crc32"] == hdr["stm32f446re"]["crc32"],
          f"node 3: old image boots after the failed verify ({b})")
    check(app_slot(3, len(f446)) == f446, "node 3: app slot unchanged after the failed verify")

    lap("no answer, verify failed")
    for node in (1, 2, 3, 4):
        shutil.copy(flash_file(node), os.path.join(OUT, f"node{node}.flash"))
    with open(os.path.join(OUT, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    print(f"flash_hil: {len(results['checks'])} checks, {len(results['failures'])} failed")
    return 1 if results["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
