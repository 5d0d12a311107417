"""Tests of the firmware image tools: tools/fwimage.py (stamp/info/verify),
tools/fw_check_nofloat.py and the stack analysis of tools/fw_report.py.

Synthetic images need nothing but Python. Tests that need the ARM toolchain skip without it.
With WALLBRACE_FW_BUILD=<BUILD dir of `make -C firmware images`>, the real images listed in its
manifest.json are verified too (all three formats, manifest consistency, no-float check).
"""

from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TOOLS = ROOT / "tools"
FWIMAGE = TOOLS / "fwimage.py"
NOFLOAT = TOOLS / "fw_check_nofloat.py"
REPORT = TOOLS / "fw_report.py"
sys.path.insert(0, str(TOOLS))

import fw_check_nofloat  # noqa: E402
import fw_report  # noqa: E402
import fwimage  # noqa: E402

SHA = "0123456789abcdef0123456789abcdef01234567"
HDR_OFF = 0x200
ARM_GCC = shutil.which("arm-none-eabi-gcc")
HOST_CC = shutil.which("cc") or shutil.which("gcc")
ARM_OBJCOPY = shutil.which("arm-none-eabi-objcopy")
needs_arm = pytest.mark.skipif(ARM_GCC is None or ARM_OBJCOPY is None,
                               reason="arm-none-eabi toolchain not installed")


def run(tool: Path, *args: str, check: bool | None = None) -> subprocess.CompletedProcess:
    r = subprocess.run([sys.executable, str(tool), *map(str, args)], capture_output=True,
                       text=True)
    if check is True:
        assert r.returncode == 0, r.stdout + r.stderr
    return r


def synthetic_image(payload_len: int = 3000, magic: int = 0x4A4F494E) -> bytes:
    """Vector-table stand-in, a version 1 header (unstamped) and a pseudo-random payload."""
    vectors = bytes((i * 7 + 3) & 0xFF for i in range(HDR_OFF))
    header = struct.pack(
        "<IHHBBBBHHBBBBIII20s12s",
        magic, 1, 64,            # magic, header version, header size
        1, 2, 3, 0,              # firmware 1.2.3, flags
        0x421, 0xC24,            # DEV_ID, CPU part
        2, 1, 0, 0,              # backend float, core API 1.0, reserved
        0x08000000, 0, 0,        # load address, length, crc (unstamped)
        bytes(20), b"testboard".ljust(12, b"\0"))
    assert len(header) == 64
    payload = bytes((i * 131 + 17) % 251 for i in range(payload_len))
    return vectors + header + payload


def independent_crc(data: bytes) -> int:
    """The payload CRC as the header documentation defines it, written independently."""
    blanked = bytearray(data)
    blanked[HDR_OFF + 0x1C:HDR_OFF + 0x20] = b"\0\0\0\0"
    return zlib.crc32(bytes(blanked)) & 0xFFFFFFFF


def to_ihex(base: int, data: bytes, width: int = 32) -> str:
    """Intel HEX writer independent of fwimage.write_ihex (records of `width` bytes)."""
    out = []

    def record(rtype: int, addr: int, payload: bytes) -> None:
        body = bytes([len(payload), addr >> 8 & 0xFF, addr & 0xFF, rtype]) + payload
        out.append(":" + body.hex().upper() + f"{(-sum(body)) & 0xFF:02X}")

    record(0x04, 0, (base >> 16).to_bytes(2, "big"))
    for off in range(0, len(data), width):
        addr = base + off
        if (addr & 0xFFFF) + width > 0x10000 and off:  # keep it simple: no segment crossing
            raise AssertionError("test image crosses a 64 KiB segment")
        record(0x00, addr & 0xFFFF, data[off:off + width])
    record(0x01, 0, b"")
    return "\n".join(out) + "\n"


@pytest.fixture
def stamped_bin(tmp_path: Path) -> Path:
    p = tmp_path / "img.bin"
    p.write_bytes(synthetic_image())
    run(FWIMAGE, "stamp", "--git-sha", SHA, "--fw-version", "1.2.3", p, check=True)
    return p


# --- stamp / info / verify on synthetic images ----------------------------------------------


def test_stamp_fills_length_crc_and_hash(stamped_bin: Path):
    data = stamped_bin.read_bytes()
    magic, hver, hsize = struct.unpack_from("<IHH", data, HDR_OFF)
    assert (magic, hver, hsize) == (0x4A4F494E, 1, 64)
    flags = data[HDR_OFF + 0x0B]
    length, crc = struct.unpack_from("<II", data, HDR_OFF + 0x18)
    assert flags & 0x01 and not flags & 0x06  # stamped, git known, clean
    assert length == len(data)
    assert crc == independent_crc(data)
    assert data[HDR_OFF + 0x20:HDR_OFF + 0x34] == bytes.fromhex(SHA)
    r = run(FWIMAGE, "verify", stamped_bin)
    assert r.returncode == 0, r.stderr
    assert "OK" in r.stdout


def test_info_prints_fields(stamped_bin: Path):
    r = run(FWIMAGE, "info", stamped_bin, check=True)
    for text in ("0x4a4f494e", "1.2.3", "testboard", "0x421", "Cortex-M4", "float32", SHA,
                 f"{stamped_bin.stat().st_size} bytes", "stamped", "verify            OK"):
        assert text in r.stdout, text
    j = json.loads(run(FWIMAGE, "info", "--json", stamped_bin, check=True).stdout)
    want = f"0x{independent_crc(stamped_bin.read_bytes()):08x}"
    assert j["valid"] and j["header"]["crc32"] == want


def test_unstamped_image_is_rejected(tmp_path: Path):
    p = tmp_path / "raw.bin"
    p.write_bytes(synthetic_image())
    r = run(FWIMAGE, "verify", p)
    assert r.returncode == 1 and "not stamped" in r.stderr


def test_one_bit_flip_is_a_crc_mismatch(stamped_bin: Path, tmp_path: Path):
    data = stamped_bin.read_bytes()
    good_crc = struct.unpack_from("<I", data, HDR_OFF + 0x1C)[0]
    for pos in (0x10, HDR_OFF + 0x24, HDR_OFF + 64 + 1234, len(data) - 1):
        bad = bytearray(data)
        bad[pos] ^= 0x08
        p = tmp_path / f"flip{pos}.bin"
        p.write_bytes(bad)
        r = run(FWIMAGE, "verify", p)
        assert r.returncode == 1, pos
        assert "CRC mismatch" in r.stderr
        assert f"header says 0x{good_crc:08x}" in r.stderr
        assert f"computed 0x{independent_crc(bytes(bad)):08x}" in r.stderr


def test_flip_in_crc_field_is_a_crc_mismatch(stamped_bin: Path, tmp_path: Path):
    bad = bytearray(stamped_bin.read_bytes())
    bad[HDR_OFF + 0x1C] ^= 0x01
    p = tmp_path / "crcfield.bin"
    p.write_bytes(bad)
    r = run(FWIMAGE, "verify", p)
    assert r.returncode == 1 and "CRC mismatch" in r.stderr


def test_truncation(stamped_bin: Path, tmp_path: Path):
    data = stamped_bin.read_bytes()
    p = tmp_path / "short.bin"
    p.write_bytes(data[:-100])
    r = run(FWIMAGE, "verify", p)
    assert r.returncode == 1 and "truncated" in r.stderr
    assert f"header says image_length = {len(data)}" in r.stderr
    p.write_bytes(data[:HDR_OFF + 10])  # cut inside the header
    r = run(FWIMAGE, "verify", p)
    assert r.returncode == 1 and "truncated" in r.stderr and "too short" in r.stderr


def test_length_mismatch(stamped_bin: Path, tmp_path: Path):
    p = tmp_path / "long.bin"
    p.write_bytes(stamped_bin.read_bytes() + b"\xff" * 16)
    r = run(FWIMAGE, "verify", p)
    assert r.returncode == 1 and "length mismatch" in r.stderr


def test_bad_magic(stamped_bin: Path, tmp_path: Path):
    bad = bytearray(stamped_bin.read_bytes())
    bad[HDR_OFF] ^= 0xFF
    p = tmp_path / "magic.bin"
    p.write_bytes(bad)
    r = run(FWIMAGE, "verify", p)
    assert r.returncode == 1 and "bad magic" in r.stderr
    # stamping an image without a header is refused too
    p2 = tmp_path / "nomagic.bin"
    p2.write_bytes(synthetic_image(magic=0x12345678))
    r = run(FWIMAGE, "stamp", "--git-sha", SHA, p2)
    assert r.returncode == 2 and "bad magic" in r.stderr


def test_fw_version_mismatch_is_refused(tmp_path: Path):
    p = tmp_path / "v.bin"
    p.write_bytes(synthetic_image())
    r = run(FWIMAGE, "stamp", "--git-sha", SHA, "--fw-version", "9.9.9", p)
    assert r.returncode == 2 and "9.9.9" in r.stderr


def test_git_unknown_and_dirty_flags(tmp_path: Path):
    p = tmp_path / "g.bin"
    p.write_bytes(synthetic_image())
    run(FWIMAGE, "stamp", "--git-sha", "none", p, check=True)
    d = p.read_bytes()
    assert d[HDR_OFF + 0x0B] & 0x02 and d[HDR_OFF + 0x20:HDR_OFF + 0x34] == bytes(20)
    p.write_bytes(synthetic_image())
    run(FWIMAGE, "stamp", "--git-sha", SHA, "--dirty", p, check=True)
    assert p.read_bytes()[HDR_OFF + 0x0B] & 0x04
    # a directory that is not a git checkout: hash unknown, all zero
    p.write_bytes(synthetic_image())
    nogit = tmp_path / "nogit"
    nogit.mkdir()
    run(FWIMAGE, "stamp", "--repo", nogit, p, check=True)
    d = p.read_bytes()
    assert d[HDR_OFF + 0x0B] & 0x02 and d[HDR_OFF + 0x20:HDR_OFF + 0x34] == bytes(20)
    assert run(FWIMAGE, "verify", p).returncode == 0


def test_hex_verify_stamp_and_corruption(stamped_bin: Path, tmp_path: Path):
    data = stamped_bin.read_bytes()
    h = tmp_path / "img.hex"
    h.write_text(to_ihex(0x08000000, data))
    r = run(FWIMAGE, "verify", h, stamped_bin, "--same")
    assert r.returncode == 0, r.stderr
    # stamping a hex directly gives the same image as stamping the bin
    raw = tmp_path / "raw.hex"
    raw.write_text(to_ihex(0x08000000, synthetic_image()))
    run(FWIMAGE, "stamp", "--git-sha", SHA, raw, check=True)
    assert run(FWIMAGE, "verify", raw, stamped_bin, "--same").returncode == 0
    # a flipped data bit (record checksum fixed up) is a CRC mismatch
    bad = bytearray(data)
    bad[2000] ^= 0x40
    h.write_text(to_ihex(0x08000000, bytes(bad)))
    r = run(FWIMAGE, "verify", h)
    assert r.returncode == 1 and "CRC mismatch" in r.stderr
    # a hex cut off before its last records
    lines = to_ihex(0x08000000, data).splitlines()
    h.write_text("\n".join(lines[:-10]) + "\n")
    r = run(FWIMAGE, "verify", h)
    assert r.returncode != 0 and "truncated" in r.stderr
    # a hex at the wrong address
    h.write_text(to_ihex(0x08004000, data))
    r = run(FWIMAGE, "verify", h)
    assert r.returncode == 1 and "load address" in r.stderr


def test_verify_same_detects_different_images(stamped_bin: Path, tmp_path: Path):
    other = tmp_path / "other.bin"
    other.write_bytes(synthetic_image(payload_len=2000))
    run(FWIMAGE, "stamp", "--git-sha", SHA, other, check=True)
    r = run(FWIMAGE, "verify", stamped_bin, other, "--same")
    assert r.returncode == 1 and "not the same image" in r.stderr


def test_internal_hex_writer_round_trips(stamped_bin: Path):
    data = stamped_bin.read_bytes()
    chunks = fwimage.parse_ihex(fwimage.write_ihex(0x08000000, data), "x")
    img = fwimage._assemble(chunks, "x", "hex")
    assert img.base == 0x08000000 and bytes(img.data) == data and img.gaps == 0


@pytest.mark.parametrize("sub", [[], ["stamp"], ["info"], ["verify"]])
def test_help(sub):
    for tool in (FWIMAGE,) if sub else (FWIMAGE, NOFLOAT, REPORT):
        r = run(tool, *sub, "--help")
        assert r.returncode == 0 and "usage" in r.stdout.lower()


@needs_arm
def test_elf_stamp_derives_matching_bin_and_hex(tmp_path: Path):
    raw = tmp_path / "raw.bin"
    raw.write_bytes(synthetic_image())
    elf = tmp_path / "raw.elf"
    subprocess.run([ARM_OBJCOPY, "-I", "binary", "-O", "elf32-littlearm",
                    "--rename-section", ".data=.image,alloc,load,readonly,data,contents",
                    "--change-addresses", "0x08000000", str(raw), str(elf)], check=True)
    out = tmp_path / "img.elf"
    run(FWIMAGE, "stamp", "--git-sha", SHA, "--objcopy", ARM_OBJCOPY, "-o", out,
        "--bin", tmp_path / "img.bin", "--hex", tmp_path / "img.hex", elf, check=True)
    r = run(FWIMAGE, "verify", out, tmp_path / "img.bin", tmp_path / "img.hex", "--same")
    assert r.returncode == 0, r.stderr
    # the stamped ELF holds the same bytes as stamping the bin directly
    run(FWIMAGE, "stamp", "--git-sha", SHA, raw, check=True)
    assert (tmp_path / "img.bin").read_bytes() == raw.read_bytes()


# --- the firmware's own boot check agrees with the tool ----------------------------------------

HARNESS_C = r"""
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include "image_check.h"
/* Maps an image file at the flash load address and runs the firmware's image_check on it.
 * argv: image.bin linked_length flash_size cpu_partno -> prints "status crc_hdr crc_calc". */
int main(int argc, char **argv)
{
    if (argc != 5) return 2;
    FILE *f = fopen(argv[1], "rb");
    if (!f) return 2;
    static uint8_t buf[1 << 20];
    size_t n = fread(buf, 1, sizeof buf, f);
    fclose(f);
    /* at the address the header names: the app slot 0x08004000, else the flash start */
    uint32_t la = 0u;
    if (n >= 0x218u) memcpy(&la, buf + 0x214, 4);
    void *want = (void *)(uintptr_t)(la == 0x08004000u ? 0x08004000u : 0x08000000u);
    void *p = mmap(want, sizeof buf, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS |
                   MAP_FIXED_NOREPLACE, -1, 0);
    if (p != want) return 77;
    memset(p, 0xFF, sizeof buf);
    memcpy(p, buf, n);
    image_check_result r;
    int st = (int)image_check((const uint8_t *)p, (uint32_t)strtoul(argv[2], 0, 0),
                              (uint32_t)strtoul(argv[3], 0, 0),
                              (uint32_t)strtoul(argv[4], 0, 0), &r);
    printf("%d %08x %08x\n", st, (unsigned)r.crc_hdr, (unsigned)r.crc_calc);
    return 0;
}
"""


@pytest.fixture(scope="module")
def boot_check(tmp_path_factory):
    if HOST_CC is None or not sys.platform.startswith("linux"):
        pytest.skip("needs a host C compiler on Linux")
    d = tmp_path_factory.mktemp("bootcheck")
    (d / "harness.c").write_text(HARNESS_C)
    common = ROOT / "firmware" / "boards" / "common"
    exe = d / "bootcheck"
    subprocess.run([HOST_CC, "-std=c11", "-O2", "-Wall", "-Werror",
                    f"-I{ROOT / 'firmware' / 'boards'}", f"-I{common}", str(d / "harness.c"),
                    str(common / "image_check.c"), str(common / "fw_crc32.c"), "-o", str(exe)],
                   check=True)

    def check_file(path: Path, linked: int, partno: int, flash: int = 512 * 1024):
        r = subprocess.run([str(exe), str(path), str(linked), str(flash), str(partno)],
                           capture_output=True, text=True)
        if r.returncode == 77:
            pytest.skip("cannot map memory at the load address on this host")
        assert r.returncode == 0, r.stderr
        st, hdr, calc = r.stdout.split()
        return int(st), int(hdr, 16), int(calc, 16)
    return check_file


def test_firmware_boot_check_matches_the_tool(boot_check, stamped_bin: Path, tmp_path: Path):
    n = stamped_bin.stat().st_size
    st, hdr, calc = boot_check(stamped_bin, n, 0xC24)
    assert (st, calc) == (0, hdr)                       # IMAGE_CHECK_OK, CRC equal
    assert calc == independent_crc(stamped_bin.read_bytes())
    bad = bytearray(stamped_bin.read_bytes())
    bad[1500] ^= 0x01
    p = tmp_path / "bad.bin"
    p.write_bytes(bad)
    assert boot_check(p, n, 0xC24)[0] == 5              # IMAGE_CHECK_BAD_CRC
    assert boot_check(stamped_bin, n - 4, 0xC24)[0] == 4  # length != linked length
    assert boot_check(stamped_bin, n, 0xC23)[0] == 6    # built for another CPU
    raw = tmp_path / "raw.bin"
    raw.write_bytes(synthetic_image())
    assert boot_check(raw, n, 0xC24)[0] == 3            # not stamped
    bad = bytearray(stamped_bin.read_bytes())
    bad[HDR_OFF + 1] ^= 0x10
    p.write_bytes(bad)
    assert boot_check(p, n, 0xC24)[0] == 1              # bad magic


# --- fw_check_nofloat ------------------------------------------------------------------------


def test_nofloat_patterns():
    disasm = "\n".join([
        "08000240 <f>:",
        " 8000240:\tee67 7a27 \tvmul.f32\ts15, s14, s15",
        " 8000244:\teef1 fa10 \tvmrs\tAPSR_nzcv, fpscr",
        " 8000248:\t4770      \tbx\tlr",
        " 800024a:\tec41 0b10 \tmcrr\tp11, 1, r0, r1, cr0",
        "08000250 <g>:",
        " 8000250:\tfb00 f001 \tmul.w\tr0, r0, r1",
        " 8000254:\tf8d2 3d88 \tldr.w\tr3, [r2, #3464]",
    ])
    hits = fw_check_nofloat.find_fp_instructions(disasm)
    assert [h[2].split()[0] for h in hits] == ["vmul.f32", "vmrs", "mcrr"]
    nm = "\n".join(["08001234 T __aeabi_ldivmod", "08001300 T __udivmoddi4",
                    "         U __aeabi_fmul",
                    "08001400 T __aeabi_i2f", "08001500 T __aeabi_ul2d", "08001600 T __addsf3",
                    "08001700 T __fixdfsi", "08001800 T __floatsisf", "08001900 T sqrtf",
                    "08002000 T ajc_joint_step", "08002100 T __aeabi_idiv"])
    assert fw_check_nofloat.find_softfloat_symbols(nm) == sorted(
        ["__aeabi_fmul", "__aeabi_i2f", "__aeabi_ul2d", "__addsf3", "__fixdfsi", "__floatsisf",
         "sqrtf"])


@needs_arm
def test_nofloat_checker_passes_integer_code_and_fails_float_code(tmp_path: Path):
    src_int = tmp_path / "i.c"
    src_int.write_text("int f(int a, long long b);\nint f(int a, long long b) "
                       "{ return (int)(b / a); }\n")
    src_flt = tmp_path / "f.c"
    src_flt.write_text("float g(float a, int b);\nfloat g(float a, int b) { return a * b; }\n")
    m3 = ["-mcpu=cortex-m3", "-mthumb", "-mfloat-abi=soft", "-O2", "-c"]
    m4f = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-O2", "-c"]
    objs = {}
    for name, src, flags in (("int_m3", src_int, m3), ("flt_m3", src_flt, m3),
                             ("flt_m4f", src_flt, m4f)):
        o = tmp_path / f"{name}.o"
        subprocess.run([ARM_GCC, *flags, str(src), "-o", str(o)], check=True)
        objs[name] = o
    assert run(NOFLOAT, objs["int_m3"]).returncode == 0
    r = run(NOFLOAT, objs["flt_m3"])  # soft float: helper calls
    assert r.returncode == 1 and "__aeabi_fmul" in r.stderr and "__aeabi_i2f" in r.stderr
    r = run(NOFLOAT, objs["flt_m4f"])  # hard float: VFP instructions
    assert r.returncode == 1 and "vmul.f32" in r.stderr


# --- fw_report stack analysis ------------------------------------------------------------------


CI_TEXT = """graph: { title: "x.c"
node: { title: "main" label: "main\\nx.c:1:5\\n48 bytes (static)" }
node: { title: "x.c:leaf" label: "leaf\\nx.c:2:5\\n16 bytes (static)" }
node: { title: "mid" label: "mid\\nx.c:3:5\\n24 bytes (static)" }
node: { title: "isr" label: "isr\\nx.c:4:5\\n8 bytes (static)" }
node: { title: "rec" label: "rec\\nx.c:5:5\\n32 bytes (static)" }
node: { title: "ind" label: "ind\\nx.c:6:5\\n8 bytes (static)" }
node: { title: "__indirect_call" label: "Indirect Call Placeholder" shape : ellipse }
edge: { sourcename: "main" targetname: "mid" label: "x.c:1:20" }
edge: { sourcename: "mid" targetname: "x.c:leaf" label: "x.c:3:20" }
edge: { sourcename: "main" targetname: "x.c:leaf" label: "x.c:1:30" }
edge: { sourcename: "isr" targetname: "x.c:leaf" label: "x.c:4:20" }
edge: { sourcename: "rec" targetname: "rec" label: "x.c:5:20" }
edge: { sourcename: "ind" targetname: "__indirect_call" label: "x.c:6:20" }
}
"""


def test_stack_deepest_chain_recursion_and_indirect(tmp_path: Path):
    (tmp_path / "x.ci").write_text(CI_TEXT)
    graph = fw_report.load_ci(str(tmp_path))
    present = {"main", "mid", "x.c:leaf", "isr", "rec", "ind"}
    dropped: set[str] = set()
    total, path, probs = fw_report.deepest(graph, "main", present, dropped)
    assert total == 48 + 24 + 16 and [graph[t].name for t in path] == ["main", "mid", "leaf"]
    assert probs == []
    total, _, probs = fw_report.deepest(graph, "rec", present, dropped)
    assert any("recursion" in p for p in probs)
    _, _, probs = fw_report.deepest(graph, "ind", present, dropped)
    assert any("indirect" in p for p in probs)


def test_disassembly_frame_estimate():
    text = "\n".join([
        "08002380 <__udivmoddi4>:",
        " 8002380:\te92d 47f0 \tstmdb\tsp!, {r4, r5, r6, r7, r8, r9, sl, lr}",
        " 8002384:\tb083      \tsub\tsp, #12",
        " 8002386:\tf000 f809 \tbl\t80023a0 <helper>",
        "080022e0 <__aeabi_ldivmod>:",
        " 8002302:\tf1ad 0c08 \tsub.w\tip, sp, #8",
        " 8002306:\te96d ce04 \tstrd\tip, lr, [sp, #-16]!",
        " 8002312:\tf000 f835 \tbl\t8002380 <__udivmoddi4>",
        " 8002316:\t4798      \tblx\tr3",
    ])
    d = fw_report.parse_disasm(text)
    assert d["__udivmoddi4"]["frame"] == 8 * 4 + 12
    assert d["__udivmoddi4"]["calls"] == {"helper"}
    assert d["__aeabi_ldivmod"]["frame"] == 16
    assert d["__aeabi_ldivmod"]["indirect"]


# --- the real images ---------------------------------------------------------------------------

FW_BUILD = os.environ.get("WALLBRACE_FW_BUILD")
needs_build = pytest.mark.skipif(not FW_BUILD or not Path(FW_BUILD, "manifest.json").exists(),
                                 reason="WALLBRACE_FW_BUILD does not point at a firmware build")


def _manifest() -> dict:
    return json.loads(Path(FW_BUILD, "manifest.json").read_text())


@needs_build
def test_real_images_verify_in_all_formats():
    images = _manifest()["images"]
    assert {i["backend"] for i in images} >= {"float", "fixed"}
    for i in images:
        paths = [Path(FW_BUILD, i[k]) for k in ("elf", "path", "hex")]
        r = run(FWIMAGE, "verify", *paths, "--same")
        assert r.returncode == 0, r.stderr
        info = json.loads(run(FWIMAGE, "info", "--json", paths[1], check=True).stdout)["header"]
        assert info["crc32"] == i["crc32"] and info["image_length"] == i["length"]
        assert info["firmware_version"] == i["firmware_version"]
        assert info["image_length"] == paths[1].stat().st_size
        assert i["flash_bytes"] <= 32768 and i["ram_bytes"] <= 8192
        assert 0 < i["stack_worst_bytes"] <= i["stack_reserved_bytes"]
        assert info["backend"] == i["backend_id"]


@needs_build
def test_real_images_pass_the_firmware_boot_check(boot_check):
    partnos = {"cortex-m4f": 0xC24, "cortex-m3": 0xC23}
    for i in _manifest()["images"]:
        st, hdr, calc = boot_check(Path(FW_BUILD, i["path"]), i["length"],
                                   partnos[i["target"]["cpu"]])
        assert st == 0 and calc == hdr == int(i["crc32"], 16)


@needs_build
def test_real_images_float_check():
    for i in _manifest()["images"]:
        r = run(NOFLOAT, Path(FW_BUILD, i["elf"]))
        if i["backend"] == "fixed" or i.get("role") == "bootloader":  # bootloaders: no float
            assert r.returncode == 0, r.stderr
        else:
            assert r.returncode == 1, "the float image must fail the no-float check"


# --- stamp refuses what would destroy or mislead (hostile-input review) ---------------------


def test_stamp_never_overwrites_its_input_or_writes_one_file_twice(tmp_path: Path):
    p = tmp_path / "img.bin"
    p.write_bytes(synthetic_image())
    before = p.read_bytes()
    r = run(FWIMAGE, "stamp", "--git-sha", SHA, p, "-o", tmp_path / "o.bin", "--bin", p)
    assert r.returncode == 2 and "--bin" in r.stderr and "is the input image" in r.stderr
    r = run(FWIMAGE, "stamp", "--git-sha", SHA, p, "-o", tmp_path / "o.bin",
            "--bin", tmp_path / "x.bin", "--hex", tmp_path / "x.bin")
    assert r.returncode == 2 and "the same file as --bin" in r.stderr
    assert p.read_bytes() == before
    assert sorted(f.name for f in tmp_path.iterdir()) == ["img.bin"]  # nothing written


def test_stamp_writes_nothing_when_an_output_cannot_be_written(tmp_path: Path):
    p = tmp_path / "img.bin"
    p.write_bytes(synthetic_image())
    afile = tmp_path / "afile"
    afile.write_text("x")
    for bad in (afile / "sub.bin", Path("/proc/wb-fwimage-test.bin")):
        r = run(FWIMAGE, "stamp", "--git-sha", SHA, p, "-o", tmp_path / "o.bin", "--hex", bad)
        assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
        assert not (tmp_path / "o.bin").exists()  # the -o output is not left half-done
    assert not list(tmp_path.glob(".fwimage-*"))  # no temporary left either


def test_stamp_refuses_a_stamped_image_cut_since(stamped_bin: Path, tmp_path: Path):
    cut = tmp_path / "cut.bin"
    cut.write_bytes(stamped_bin.read_bytes()[:2000])
    r = run(FWIMAGE, "stamp", "--git-sha", SHA, cut)
    assert r.returncode == 2 and "cut or padded since" in r.stderr
    assert run(FWIMAGE, "verify", "--no-manifest", cut).returncode == 1  # still not OK
    # the same length again (a new hash, say) is a fine re-stamp
    assert run(FWIMAGE, "stamp", "--git-sha", "f" * 40, stamped_bin).returncode == 0


def test_stamp_options_that_would_be_ignored_are_refused(tmp_path: Path):
    p = tmp_path / "img.bin"
    p.write_bytes(synthetic_image())
    r = run(FWIMAGE, "stamp", "--dirty", p)
    assert r.returncode == 2 and "--dirty goes with --git-sha" in r.stderr
    r = run(FWIMAGE, "stamp", "--repo", tmp_path / "nope", p)
    assert r.returncode == 2 and "not a folder" in r.stderr
    r = run(FWIMAGE, "stamp", "--git-sha", SHA, "--objcopy", "/nonexistent-objcopy", p)
    assert r.returncode == 2 and "no such program" in r.stderr


def test_verify_refuses_a_device_and_a_foreign_manifest(stamped_bin: Path, tmp_path: Path):
    link = tmp_path / "zero.bin"
    link.symlink_to("/dev/zero")
    r = subprocess.run([sys.executable, str(FWIMAGE), "verify", "--no-manifest", str(link)],
                       capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and "not a regular file" in r.stderr
    m = tmp_path / "manifest.json"
    m.write_text(json.dumps({"format": 99, "images": []}))
    r = run(FWIMAGE, "verify", "--manifest", m, stamped_bin)
    assert r.returncode == 2 and "format 99" in r.stderr
    r = run(FWIMAGE, "verify", "--manifest", tmp_path, stamped_bin)
    assert r.returncode == 2 and "is a folder" in r.stderr
