#!/usr/bin/env python3
"""fwimage.py - stamp, inspect and verify joint firmware images (.elf, .bin, .hex).

The image header (firmware/boards/image_header.h is the reference; the table is repeated in
HEADER_FIELDS below) sits at offset 0x200 from the image start, right after the vector table.
The image is every loaded byte from the load address (0x08004000 for an application, in the app
slot after the bootloader; 0x08000000 for the bootloader) to the end of the .data
initializers: exactly the .bin, the data records of the .hex, the PROGBITS sections of the .elf
at their load addresses. Gaps (none in images built by boards.mk) read as 0xFF, the erased
flash value, in all three formats.

PAYLOAD and CRC: CRC-32 (IEEE 802.3, zlib.crc32) over image bytes [0, image_length) with the 4
bytes of the header's crc32 field taken as zero. The boot check in the firmware computes the
same (firmware/boards/common/image_check.c).

Subcommands (each has --help):
  stamp   write image_length, git hash, flags and CRC into an image's header
  info    print the header fields
  verify  exit 0 if magic, header version, length and CRC are good and the image is the one
          the build manifest lists under its file name (when a manifest.json is next to the
          images, or --manifest); otherwise print what is wrong and exit 1 (2 for unreadable
          or damaged files, e.g. a cut or bit-flipped ELF, and usage errors)

Python 3 standard library only.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import stat
import struct
import subprocess
import sys
import tempfile
import zlib
from dataclasses import dataclass

MAGIC = 0x4A4F494E
HEADER_VERSION = 1
HEADER_OFFSET = 0x200
HEADER_SIZE = 64
LOAD_ADDRESS = 0x08000000  # flash start: where the bootloader image is linked
APP_LOAD_ADDRESS = 0x08004000  # the app slot after the bootloader (firmware/boot/wb_boot_boards.h)
LOAD_ADDRESSES = (LOAD_ADDRESS, APP_LOAD_ADDRESS)
ERASED = 0xFF

FLAG_STAMPED = 0x01
FLAG_GIT_UNKNOWN = 0x02
FLAG_GIT_DIRTY = 0x04

# (name, struct format, offset) - little-endian, 64 bytes; mirrors image_header.h.
HEADER_FIELDS = [
    ("magic", "I", 0x00),
    ("header_version", "H", 0x04),
    ("header_size", "H", 0x06),
    ("fw_major", "B", 0x08),
    ("fw_minor", "B", 0x09),
    ("fw_patch", "B", 0x0A),
    ("flags", "B", 0x0B),
    ("target_devid", "H", 0x0C),
    ("cpu_partno", "H", 0x0E),
    ("backend", "B", 0x10),
    ("core_api_major", "B", 0x11),
    ("core_api_minor", "B", 0x12),
    ("reserved0", "B", 0x13),
    ("load_address", "I", 0x14),
    ("image_length", "I", 0x18),
    ("crc32", "I", 0x1C),
    ("git_sha1", "20s", 0x20),
    ("board", "12s", 0x34),
]
HEADER_STRUCT = struct.Struct("<" + "".join(f for _, f, _ in HEADER_FIELDS))
assert HEADER_STRUCT.size == HEADER_SIZE
_off = 0
for _name, _fmt, _o in HEADER_FIELDS:
    assert _o == _off, _name
    _off += struct.calcsize("<" + _fmt)
CRC_FIELD_OFFSET = HEADER_OFFSET + 0x1C

BACKENDS = {1: "fixed-q16.16", 2: "float32"}
DEVIDS = {0x421: "STM32F446", 0x411: "STM32F2xx"}
PARTNOS = {0xC24: "Cortex-M4", 0xC23: "Cortex-M3"}

EXIT_OK, EXIT_BAD, EXIT_USAGE = 0, 1, 2


class ImageError(Exception):
    """The file is not a readable image (format problem, not a verification result)."""


# ---------------------------------------------------------------------------------------------
# Image model: a base address and contiguous bytes.


@dataclass
class Image:
    path: str
    kind: str  # "bin", "hex", "elf"
    base: int
    data: bytearray
    gaps: int = 0  # bytes filled with 0xFF between records/sections


def _assemble(chunks: list[tuple[int, bytes]], path: str, kind: str) -> Image:
    chunks = [(a, d) for a, d in chunks if d]
    if not chunks:
        raise ImageError(f"{path}: no loadable data")
    chunks.sort()
    base = chunks[0][0]
    end = max(a + len(d) for a, d in chunks)
    if end - base > 64 * 1024 * 1024:
        raise ImageError(f"{path}: loadable data spans {end - base} bytes (not one flash image)")
    buf = bytearray([ERASED]) * (end - base)
    covered = bytearray(end - base)
    for a, d in chunks:
        o = a - base
        if any(covered[o:o + len(d)]):
            raise ImageError(f"{path}: overlapping data at 0x{a:08x}")
        buf[o:o + len(d)] = d
        covered[o:o + len(d)] = b"\x01" * len(d)
    gaps = covered.count(0)
    return Image(path, kind, base, buf, gaps)


def parse_ihex(text: str, path: str) -> list[tuple[int, bytes]]:
    chunks: list[tuple[int, bytes]] = []
    upper = 0
    seen_eof = False
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line:
            continue
        if not line.startswith(":"):
            raise ImageError(f"{path}:{lineno}: not an Intel HEX record")
        try:
            rec = bytes.fromhex(line[1:])
        except ValueError as e:
            raise ImageError(f"{path}:{lineno}: bad hex digits") from e
        if len(rec) < 5 or len(rec) != rec[0] + 5:
            raise ImageError(f"{path}:{lineno}: record length mismatch")
        if sum(rec) & 0xFF:
            raise ImageError(f"{path}:{lineno}: record checksum mismatch")
        addr, rtype, payload = (rec[1] << 8) | rec[2], rec[3], rec[4:4 + rec[0]]
        if seen_eof:
            raise ImageError(f"{path}:{lineno}: data after end-of-file record")
        if rtype == 0x00:
            chunks.append((upper + addr, bytes(payload)))
        elif rtype == 0x01:
            seen_eof = True
        elif rtype == 0x02:
            upper = int.from_bytes(payload, "big") << 4
        elif rtype == 0x04:
            upper = int.from_bytes(payload, "big") << 16
        elif rtype in (0x03, 0x05):
            pass  # start address records
        else:
            raise ImageError(f"{path}:{lineno}: unknown record type {rtype:#04x}")
    if not seen_eof:
        raise ImageError(f"{path}: no end-of-file record (truncated hex)")
    return chunks


def write_ihex(base: int, data: bytes) -> str:
    lines = []

    def rec(rtype: int, addr: int, payload: bytes) -> str:
        body = bytes([len(payload), (addr >> 8) & 0xFF, addr & 0xFF, rtype]) + payload
        return ":" + (body + bytes([(-sum(body)) & 0xFF])).hex().upper()

    upper = None
    for off in range(0, len(data), 16):
        addr = base + off
        if upper != addr >> 16:
            upper = addr >> 16
            lines.append(rec(0x04, 0, upper.to_bytes(2, "big")))
        lines.append(rec(0x00, addr & 0xFFFF, bytes(data[off:off + 16])))
    lines.append(rec(0x01, 0, b""))
    return "\n".join(lines) + "\n"


# ELF32 little-endian, the parts needed: section headers and program headers.
SHT_PROGBITS, SHT_NOBITS = 1, 8
SHF_WRITE, SHF_ALLOC, SHF_EXECINSTR = 0x1, 0x2, 0x4
PT_LOAD = 1


@dataclass
class ElfSection:
    name: str
    type: int
    flags: int
    addr: int
    offset: int
    size: int
    lma: int


ELF32_EHDR_SIZE, ELF32_PHDR_SIZE, ELF32_SHDR_SIZE, ELF32_SYM_SIZE = 52, 32, 40, 16
EM_ARM = 40


def _elf_range(path: str, blob: bytes, what: str, offset: int, size: int) -> None:
    """ImageError unless blob[offset:offset + size] lies inside the file."""
    if offset + size > len(blob):
        raise ImageError(f"{path}: damaged ELF: {what} at offset {offset} ({size} bytes): "
                         f"past the end of the file ({len(blob)} bytes; truncated?)")


def _elf_name(path: str, names: bytes, offset: int, what: str) -> str:
    end = names.find(b"\0", offset)
    if offset >= len(names) or end < 0:
        raise ImageError(f"{path}: damaged ELF: the name of {what} (offset {offset}) is not in "
                         f"its string table ({len(names)} bytes)")
    try:
        return names[offset:end].decode("ascii")
    except UnicodeDecodeError:
        raise ImageError(f"{path}: damaged ELF: the name of {what} is not ASCII") from None


def elf_sections(blob: bytes, path: str) -> list[ElfSection]:
    """The section headers, every offset and size checked against the file: a damaged or cut
    ELF is an ImageError saying what does not fit, never a struct.error."""
    if blob[:4] != b"\x7fELF":
        raise ImageError(f"{path}: not an ELF file")
    if len(blob) < ELF32_EHDR_SIZE:
        raise ImageError(f"{path}: damaged ELF: {len(blob)} bytes, shorter than the "
                         f"{ELF32_EHDR_SIZE}-byte ELF32 header (truncated)")
    if blob[4] != 1 or blob[5] != 1:
        raise ImageError(f"{path}: only 32-bit little-endian ELF is supported "
                         f"(EI_CLASS {blob[4]}, EI_DATA {blob[5]})")
    (e_machine, e_version) = struct.unpack_from("<HI", blob, 0x12)
    if e_machine != EM_ARM or e_version != 1 or blob[6] != 1:
        raise ImageError(f"{path}: damaged or foreign ELF: e_machine {e_machine} (ARM is "
                         f"{EM_ARM}), e_version {e_version}, EI_VERSION {blob[6]} (both 1)")
    (e_phoff, e_shoff) = struct.unpack_from("<II", blob, 0x1C)
    (e_ehsize, e_phentsize, e_phnum, e_shentsize, e_shnum, e_shstrndx) = struct.unpack_from(
        "<HHHHHH", blob, 0x28)
    if e_ehsize != ELF32_EHDR_SIZE:
        raise ImageError(f"{path}: damaged ELF: e_ehsize {e_ehsize}, expected {ELF32_EHDR_SIZE}")
    if e_phnum and e_phentsize != ELF32_PHDR_SIZE:
        raise ImageError(f"{path}: damaged ELF: e_phentsize {e_phentsize}, expected "
                         f"{ELF32_PHDR_SIZE}")
    if e_shentsize != ELF32_SHDR_SIZE:
        raise ImageError(f"{path}: damaged ELF: e_shentsize {e_shentsize}, expected "
                         f"{ELF32_SHDR_SIZE}")
    if e_shnum == 0:
        raise ImageError(f"{path}: no section headers")
    _elf_range(path, blob, f"the {e_phnum} program headers", e_phoff, e_phnum * e_phentsize)
    _elf_range(path, blob, f"the {e_shnum} section headers", e_shoff, e_shnum * e_shentsize)
    phdrs = []
    for i in range(e_phnum):
        p_type, p_offset, p_vaddr, p_paddr, p_filesz, p_memsz = struct.unpack_from(
            "<IIIIII", blob, e_phoff + i * e_phentsize)
        if p_type == PT_LOAD:
            phdrs.append((p_offset, p_vaddr, p_paddr, p_filesz, p_memsz))
    raw = [struct.unpack_from("<IIIIIIIIII", blob, e_shoff + i * e_shentsize)
           for i in range(e_shnum)]
    if e_shstrndx >= e_shnum:
        raise ImageError(f"{path}: damaged ELF: section name table index {e_shstrndx}, but "
                         f"there are {e_shnum} sections")
    strtab = raw[e_shstrndx]
    _elf_range(path, blob, "the section name table", strtab[4], strtab[5])
    names = blob[strtab[4]:strtab[4] + strtab[5]]
    out = []
    for i, (sh_name, sh_type, sh_flags, sh_addr, sh_offset, sh_size, *_) in enumerate(raw):
        name = _elf_name(path, names, sh_name, f"section {i}") if i else ""
        if sh_type != SHT_NOBITS and sh_size:
            _elf_range(path, blob, f"section {name or i}", sh_offset, sh_size)
        lma = sh_addr
        for p_offset, p_vaddr, p_paddr, p_filesz, _ in phdrs:
            if sh_type != SHT_NOBITS and p_offset <= sh_offset < p_offset + max(p_filesz, 1):
                lma = p_paddr + (sh_offset - p_offset)
                break
        out.append(ElfSection(name, sh_type, sh_flags, sh_addr, sh_offset, sh_size, lma))
    return out


def elf_loaded(sections: list[ElfSection]) -> list[ElfSection]:
    """Sections that end up in flash: allocated, with contents (what objcopy -O binary emits)."""
    return [s for s in sections
            if s.flags & SHF_ALLOC and s.type != SHT_NOBITS and s.size > 0]


def elf_symbols(blob: bytes, path: str) -> dict[str, tuple[int, int, int]]:
    """name -> (value, size, info) from .symtab."""
    sections = elf_sections(blob, path)
    symtab = next((s for s in sections if s.name == ".symtab"), None)
    strtab = next((s for s in sections if s.name == ".strtab"), None)
    out: dict[str, tuple[int, int, int]] = {}
    if symtab is None or strtab is None:
        return out
    strs = blob[strtab.offset:strtab.offset + strtab.size]
    for i in range(symtab.size // ELF32_SYM_SIZE):  # elf_sections checked the extent
        st_name, st_value, st_size, st_info, _, _ = struct.unpack_from(
            "<IIIBBH", blob, symtab.offset + ELF32_SYM_SIZE * i)
        if st_name:
            name = _elf_name(path, strs, st_name, f"symbol {i}")
            out.setdefault(name, (st_value, st_size, st_info))
    return out


MAX_IMAGE_BYTES = 16 << 20  # far above any flash here (512 KiB); an ELF with debug info fits


def load_image(path: str) -> Image:
    try:
        st = os.stat(path)
        if not stat.S_ISREG(st.st_mode):  # a device or a FIFO: not an image, and may not end
            raise ImageError(f"{path}: not a regular file")
        if st.st_size > MAX_IMAGE_BYTES:
            raise ImageError(f"{path}: {st.st_size} bytes is not a firmware image")
        with open(path, "rb") as f:
            blob = f.read()
    except OSError as e:
        raise ImageError(f"{path}: {e.strerror}") from e
    kind = image_kind(path, blob)
    if kind == "elf":
        secs = elf_loaded(elf_sections(blob, path))
        return _assemble([(s.lma, blob[s.offset:s.offset + s.size]) for s in secs], path, kind)
    if kind == "hex":
        try:
            text = blob.decode("ascii")
        except UnicodeDecodeError as e:
            raise ImageError(f"{path}: not ASCII (not an Intel HEX file)") from e
        return _assemble(parse_ihex(text, path), path, kind)
    if not blob:
        raise ImageError(f"{path}: empty file")
    # A .bin carries no address: the header says where it was linked (an application in the app
    # slot, the bootloader at the flash start); without a usable header, the flash start.
    base = LOAD_ADDRESS
    if len(blob) >= HEADER_OFFSET + HEADER_SIZE:
        h = parse_header(blob)
        if h["magic"] == MAGIC and h["load_address"] in LOAD_ADDRESSES:
            base = h["load_address"]
    return Image(path, "bin", base, bytearray(blob))


def image_kind(path: str, blob: bytes | None = None) -> str:
    ext = os.path.splitext(path)[1].lower()
    if ext in (".elf", ".axf", ".out"):
        return "elf"
    if ext in (".hex", ".ihex", ".ihx"):
        return "hex"
    if ext == ".bin":
        return "bin"
    if blob is not None:
        if blob[:4] == b"\x7fELF":
            return "elf"
        if blob[:1] == b":":
            return "hex"
    return "bin"


# ---------------------------------------------------------------------------------------------
# Header and CRC.


def parse_header(data: bytes) -> dict:
    if len(data) < HEADER_OFFSET + HEADER_SIZE:
        raise ValueError("too short for a header")
    vals = HEADER_STRUCT.unpack_from(data, HEADER_OFFSET)
    return {name: v for (name, _, _), v in zip(HEADER_FIELDS, vals)}


def pack_header(h: dict) -> bytes:
    return HEADER_STRUCT.pack(*(h[name] for name, _, _ in HEADER_FIELDS))


def payload_crc(data: bytes, length: int) -> int:
    """CRC-32 of data[0:length] with the header's crc32 field read as zero."""
    c = zlib.crc32(data[:CRC_FIELD_OFFSET])
    c = zlib.crc32(b"\0\0\0\0", c)
    c = zlib.crc32(data[CRC_FIELD_OFFSET + 4:length], c)
    return c & 0xFFFFFFFF


def version_str(h: dict) -> str:
    return f"{h['fw_major']}.{h['fw_minor']}.{h['fw_patch']}"


def git_hex(h: dict) -> str:
    return h["git_sha1"].hex()


def board_str(h: dict) -> str:
    return h["board"].split(b"\0", 1)[0].decode("ascii", "replace")


def check(img: Image) -> tuple[bool, list[str], dict | None]:
    """Verification of one image. Returns (ok, messages, header or None)."""
    data = img.data
    where = f"{img.path}"
    if img.base not in LOAD_ADDRESSES and img.kind != "bin":
        return False, [f"{where}: load address mismatch: image starts at 0x{img.base:08x}, "
                       f"expected 0x{LOAD_ADDRESS:08x} (bootloader) or 0x{APP_LOAD_ADDRESS:08x} "
                       f"(application)"], None
    if len(data) < HEADER_OFFSET + HEADER_SIZE:
        return False, [f"{where}: truncated: {len(data)} bytes, too short to hold the "
                       f"{HEADER_SIZE}-byte image header at offset 0x{HEADER_OFFSET:x}"], None
    h = parse_header(data)
    if h["magic"] != MAGIC:
        return False, [f"{where}: bad magic: 0x{h['magic']:08x} at offset 0x{HEADER_OFFSET:x}, "
                       f"expected 0x{MAGIC:08x} (not a joint image, or header not at "
                       f"0x{HEADER_OFFSET:x})"], h
    if h["header_version"] != HEADER_VERSION or h["header_size"] != HEADER_SIZE:
        return False, [f"{where}: unsupported header: version {h['header_version']} size "
                       f"{h['header_size']} (this tool knows version {HEADER_VERSION}, size "
                       f"{HEADER_SIZE})"], h
    if h["load_address"] != img.base:
        return False, [f"{where}: load address mismatch: header says 0x{h['load_address']:08x}, "
                       f"image starts at 0x{img.base:08x}"], h
    if not h["flags"] & FLAG_STAMPED or h["image_length"] == 0:
        return False, [f"{where}: not stamped: image_length {h['image_length']}, flags "
                       f"0x{h['flags']:02x} (run `fwimage.py stamp`)"], h
    n = h["image_length"]
    if len(data) < n:
        return False, [f"{where}: truncated: image has {len(data)} bytes but the header says "
                       f"image_length = {n}"], h
    if len(data) > n:
        return False, [f"{where}: length mismatch: image has {len(data)} bytes, header says "
                       f"image_length = {n} ({len(data) - n} bytes more)"], h
    crc = payload_crc(data, n)
    if crc != h["crc32"]:
        return False, [f"{where}: CRC mismatch: header says 0x{h['crc32']:08x}, computed "
                       f"0x{crc:08x} over {n} bytes"], h
    msgs = [f"{where}: OK ({img.kind}, {n} bytes, CRC 0x{crc:08x}, v{version_str(h)}, "
            f"{board_str(h)}, {BACKENDS.get(h['backend'], h['backend'])}, "
            f"git {git_hex(h)[:12]}{' dirty' if h['flags'] & FLAG_GIT_DIRTY else ''}"
            f"{' unknown' if h['flags'] & FLAG_GIT_UNKNOWN else ''})"]
    if img.gaps:
        msgs.append(f"{where}: note: {img.gaps} gap bytes read as 0x{ERASED:02X}")
    return True, msgs, h


# ---------------------------------------------------------------------------------------------
# The build's manifest (tools/fw_report.py manifest): which image each file name must hold.

MANIFEST_NAME = "manifest.json"


def find_manifest(image_path: str) -> str | None:
    """The manifest next to the images: in the image's folder or its parent (build/firmware/
    manifest.json for build/firmware/images/*), or None."""
    d = os.path.dirname(os.path.abspath(image_path))
    for cand in (d, os.path.dirname(d)):
        m = os.path.join(cand, MANIFEST_NAME)
        if os.path.isfile(m):
            return m
    return None


MANIFEST_FORMAT = 1  # what tools/fw_report.py writes


def load_manifest(path: str) -> list[dict]:
    if os.path.isdir(path):
        raise ImageError(f"manifest {path}: is a folder (the manifest is build/firmware/"
                         f"{MANIFEST_NAME})")
    try:
        with open(path, "rb") as f:
            data = json.loads(f.read().decode("utf-8"))
    except OSError as e:
        raise ImageError(f"manifest {path}: {e.strerror}") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ImageError(f"manifest {path}: not valid JSON ({e})") from None
    images = data.get("images") if isinstance(data, dict) else None
    if not isinstance(images, list) or not all(isinstance(i, dict) for i in images):
        raise ImageError(f"manifest {path}: no 'images' list")
    if data.get("format") != MANIFEST_FORMAT:
        raise ImageError(f"manifest {path}: format {data.get('format')!r}, this tool reads "
                         f"format {MANIFEST_FORMAT}")
    return images


def manifest_entry(images: list[dict], manifest: str, image_path: str) -> dict | None:
    """The entry whose .bin, .elf or .hex is this file (paths relative to the manifest)."""
    me = os.path.realpath(image_path)
    base = os.path.dirname(os.path.abspath(manifest))
    for e in images:
        for k in ("path", "elf", "hex"):
            if isinstance(e.get(k), str) and os.path.realpath(os.path.join(base, e[k])) == me:
                return e
    return None


def manifest_problems(img: Image, h: dict, manifest: str) -> list[str]:
    """What differs between the image's header and the manifest's entry for its file name
    (name, target board, backend, length, CRC); [] when it is the listed image. Two images of
    one build swapped under each other's names each verify alone: this is what tells."""
    entry = manifest_entry(load_manifest(manifest), manifest, img.path)
    if entry is None:
        return [f"{img.path}: not listed in {manifest} (--manifest FILE names another, "
                "--no-manifest verifies the image alone)"]
    diffs = []
    try:
        want = [("board", str((entry.get("target") or {}).get("board")), board_str(h)),
                ("backend", str(entry.get("backend_id")), str(h["backend"])),
                ("length", str(entry.get("length")), str(h["image_length"])),
                ("CRC", f"0x{int(str(entry.get('crc32')), 16):08x}", f"0x{h['crc32']:08x}")]
    except ValueError:
        raise ImageError(f"manifest {manifest}: entry {entry.get('name')!r}: crc32 "
                         f"{entry.get('crc32')!r} is not a hex number") from None
    for what, listed, found in want:
        if listed != found:
            diffs.append(f"{what} {found} (manifest: {listed})")
    if diffs:
        return [f"{img.path}: not the image {manifest} lists under this name "
                f"({entry.get('name')}): " + ", ".join(diffs)]
    return []


def check_with_manifest(img: Image, manifest: str | None) -> tuple[bool, list[str], dict | None]:
    """check(), then, for an intact image and a manifest, manifest_problems()."""
    ok, msgs, h = check(img)
    if ok and manifest is not None:
        problems = manifest_problems(img, h, manifest)
        if problems:
            return False, problems, h
        msgs = [msgs[0][:-1] + f", as listed in {manifest})"] + msgs[1:]
    return ok, msgs, h


def _manifest_for(args, path: str) -> str | None:
    if args.no_manifest:
        return None
    if args.manifest:
        if os.path.isdir(args.manifest):
            raise ImageError(f"--manifest {args.manifest}: is a folder (the manifest is "
                             f"build/firmware/{MANIFEST_NAME})")
        if not os.path.isfile(args.manifest):
            raise ImageError(f"--manifest {args.manifest}: no such file")
        return args.manifest
    return find_manifest(path)


# ---------------------------------------------------------------------------------------------
# Git identity.


def git_identity(repo: str) -> tuple[bytes, int]:
    """(20-byte SHA-1, flags) of the checkout at repo; zeros + GIT_UNKNOWN if unavailable.
    Read-only: `git rev-parse HEAD` and `git status --porcelain` (dirty = any tracked change
    or untracked, not ignored file)."""
    try:
        sha = subprocess.run(["git", "-C", repo, "rev-parse", "HEAD"], capture_output=True,
                             text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return bytes(20), FLAG_GIT_UNKNOWN
    text = sha.stdout.strip()
    if sha.returncode != 0 or len(text) != 40:
        return bytes(20), FLAG_GIT_UNKNOWN
    try:
        digest = bytes.fromhex(text)
    except ValueError:
        return bytes(20), FLAG_GIT_UNKNOWN
    flags = 0
    try:
        st = subprocess.run(["git", "-C", repo, "status", "--porcelain"],
                            capture_output=True, text=True, timeout=60)
        if st.returncode != 0 or st.stdout.strip():
            flags |= FLAG_GIT_DIRTY
    except (OSError, subprocess.SubprocessError):
        flags |= FLAG_GIT_DIRTY
    return digest, flags


# ---------------------------------------------------------------------------------------------
# Commands.


def stamp_bytes(data: bytearray, sha: bytes, git_flags: int, fw_version: str | None,
                path: str) -> dict:
    """Stamps data (the whole image) in place; returns the new header."""
    if len(data) < HEADER_OFFSET + HEADER_SIZE:
        raise ImageError(f"{path}: truncated: too short to hold the image header")
    h = parse_header(data)
    if h["magic"] != MAGIC:
        raise ImageError(f"{path}: bad magic 0x{h['magic']:08x}: no image header at "
                         f"0x{HEADER_OFFSET:x}")
    if h["header_version"] != HEADER_VERSION or h["header_size"] != HEADER_SIZE:
        raise ImageError(f"{path}: unsupported header version {h['header_version']}")
    if fw_version is not None and version_str(h) != fw_version:
        raise ImageError(f"{path}: header carries version {version_str(h)} but --fw-version is "
                         f"{fw_version}")
    if h["flags"] & FLAG_STAMPED and h["image_length"] != len(data):
        # stamping would bless a file cut or padded since it was stamped (verify then says OK)
        raise ImageError(f"{path}: stamped for {h['image_length']} bytes but holds {len(data)}: "
                         "cut or padded since; stamp the build's own image")
    h["image_length"] = len(data)
    h["git_sha1"] = sha
    h["flags"] = (h["flags"] & ~(FLAG_GIT_UNKNOWN | FLAG_GIT_DIRTY)) | FLAG_STAMPED | git_flags
    h["crc32"] = 0
    data[HEADER_OFFSET:HEADER_OFFSET + HEADER_SIZE] = pack_header(h)
    h["crc32"] = payload_crc(data, len(data))
    data[HEADER_OFFSET:HEADER_OFFSET + HEADER_SIZE] = pack_header(h)
    return h


class _Staged:
    """The outputs of one command, written to temporary files beside their final names and
    renamed only when all are written and checked: a failure leaves every output as it was."""

    def __init__(self):
        self.items: list[tuple[str, str]] = []  # (temporary, final)

    def file(self, final: str) -> str:
        d = os.path.dirname(os.path.abspath(final))
        try:  # the same suffix: image_kind() of the temporary is the final's
            fd, tmp = tempfile.mkstemp(dir=d, prefix=".fwimage-", suffix=os.path.splitext(final)[1])
        except OSError as e:
            raise ImageError(f"{final}: cannot write there: {e.strerror or e}") from None
        os.close(fd)
        self.items.append((tmp, final))
        return tmp

    def write(self, final: str, blob: bytes) -> str:
        tmp = self.file(final)
        try:
            with open(tmp, "wb") as f:
                f.write(blob)
        except OSError as e:
            raise ImageError(f"{final}: cannot write it: {e.strerror or e}") from None
        return tmp

    def commit(self) -> None:
        for tmp, final in self.items:
            try:
                os.replace(tmp, final)
            except OSError as e:
                raise ImageError(f"{final}: cannot write it: {e.strerror or e}") from None
        self.items = []

    def discard(self) -> None:
        for tmp, _ in self.items:
            if os.path.exists(tmp):
                os.unlink(tmp)
        self.items = []


def _check_outputs(src: str, outputs: list[tuple[str, str | None]]) -> None:
    """Before anything is written: no output is another output, no --bin/--hex is the input,
    and each goes into an existing writable folder."""
    seen: dict[str, str] = {}
    rsrc = os.path.realpath(src)
    for opt, p in outputs:
        if not p:
            continue
        r = os.path.realpath(p)
        if opt != "-o" and r == rsrc:
            raise ImageError(f"{opt} {p}: is the input image, which it would overwrite")
        if r in seen:
            raise ImageError(f"{opt} {p}: the same file as {seen[r]}")
        seen[r] = f"{opt} {p}"
        if os.path.isdir(p):
            raise ImageError(f"{opt} {p}: is a folder")
        d = os.path.dirname(os.path.abspath(p))
        if not os.path.isdir(d):
            raise ImageError(f"{opt} {p}: {d} is not a folder")
        if not os.access(d, os.W_OK | os.X_OK):
            raise ImageError(f"{opt} {p}: {d} is not writable")


def _resolve_git(args) -> tuple[bytes, int]:
    if args.dirty and args.git_sha is None:
        raise ImageError("--dirty goes with --git-sha (without it, git says whether the tree "
                         "is dirty)")
    if args.git_sha is None and not os.path.isdir(args.repo):
        raise ImageError(f"--repo {args.repo}: not a folder")
    if args.git_sha is not None:
        s = args.git_sha.strip().lower()
        if s in ("", "none", "unknown"):
            return bytes(20), FLAG_GIT_UNKNOWN | (FLAG_GIT_DIRTY if args.dirty else 0)
        if len(s) != 40:
            raise ImageError(f"--git-sha must be 40 hex digits, got {len(s)}")
        return bytes.fromhex(s), FLAG_GIT_DIRTY if args.dirty else 0
    return git_identity(args.repo)


def cmd_stamp(args) -> int:
    sha, gflags = _resolve_git(args)
    src = args.image
    kind = image_kind(src)
    out = args.output or src
    _check_outputs(src, [("-o", out), ("--bin", args.bin), ("--hex", args.hex)])
    objcopy = args.objcopy or shutil.which("arm-none-eabi-objcopy")
    if args.objcopy and not shutil.which(args.objcopy):
        raise ImageError(f"--objcopy {args.objcopy}: no such program")
    staged = _Staged()
    try:
        if kind == "elf":
            with open(src, "rb") as f:
                blob = bytearray(f.read())
            img = load_image(src)
            h = stamp_bytes(img.data, sha, gflags, args.fw_version, src)
            # Patch the header bytes in the ELF file at the file offset of its section.
            hdr_addr = img.base + HEADER_OFFSET
            for s in elf_loaded(elf_sections(bytes(blob), src)):
                if s.lma <= hdr_addr and hdr_addr + HEADER_SIZE <= s.lma + s.size:
                    o = s.offset + (hdr_addr - s.lma)
                    blob[o:o + HEADER_SIZE] = img.data[HEADER_OFFSET:HEADER_OFFSET + HEADER_SIZE]
                    break
            else:
                raise ImageError(f"{src}: no section holds the header at 0x{hdr_addr:08x}")
            elf_tmp = staged.write(out, bytes(blob))
            written = [(elf_tmp, out)]
            for target, fmt in ((args.bin, "binary"), (args.hex, "ihex")):
                if not target:
                    continue
                if objcopy:
                    tmp = staged.file(target)
                    extra = ["--gap-fill", "0xff"] if fmt == "binary" else []
                    r = subprocess.run([objcopy, "-O", fmt, *extra, elf_tmp, tmp],
                                       capture_output=True, text=True)
                    if r.returncode != 0:
                        raise ImageError(f"objcopy failed for {target}: {r.stderr.strip()}")
                elif fmt == "binary":
                    tmp = staged.write(target, bytes(img.data))
                else:
                    tmp = staged.write(target, write_ihex(img.base, img.data).encode())
                written.append((tmp, target))
            # All outputs must be the same image.
            for tmp, final in written:
                other = load_image(tmp)
                if other.base != img.base or other.data != img.data:
                    raise ImageError(f"{final}: differs from the stamped image after conversion")
        else:
            img = load_image(src)
            h = stamp_bytes(img.data, sha, gflags, args.fw_version, src)
            for target, fmt in ((out, image_kind(out)), (args.bin, "bin"), (args.hex, "hex")):
                if target:
                    staged.write(target, write_ihex(img.base, img.data).encode() if fmt == "hex"
                                 else bytes(img.data))
        staged.commit()
    finally:
        staged.discard()
    if not args.quiet:
        print(f"fwimage: stamped {out}: {h['image_length']} bytes, CRC 0x{h['crc32']:08x}, "
              f"v{version_str(h)}, git {git_hex(h)}"
              f"{' (dirty)' if h['flags'] & FLAG_GIT_DIRTY else ''}"
              f"{' (unknown)' if h['flags'] & FLAG_GIT_UNKNOWN else ''}")
    return EXIT_OK


def header_summary(img: Image, manifest: str | None = None) -> dict:
    ok, msgs, h = check_with_manifest(img, manifest)
    info = {"path": img.path, "format": img.kind, "base": img.base, "size": len(img.data),
            "valid": ok, "messages": msgs}
    if h is not None:
        info["header"] = {
            "magic": f"0x{h['magic']:08x}",
            "header_version": h["header_version"],
            "header_size": h["header_size"],
            "firmware_version": version_str(h),
            "flags": h["flags"],
            "stamped": bool(h["flags"] & FLAG_STAMPED),
            "git_unknown": bool(h["flags"] & FLAG_GIT_UNKNOWN),
            "git_dirty": bool(h["flags"] & FLAG_GIT_DIRTY),
            "target_devid": h["target_devid"],
            "cpu_partno": h["cpu_partno"],
            "backend": h["backend"],
            "backend_name": BACKENDS.get(h["backend"], "unknown"),
            "core_api": f"{h['core_api_major']}.{h['core_api_minor']}",
            "load_address": f"0x{h['load_address']:08x}",
            "image_length": h["image_length"],
            "crc32": f"0x{h['crc32']:08x}",
            "git_sha1": git_hex(h),
            "board": board_str(h),
        }
    return info


def cmd_info(args) -> int:
    rc = EXIT_OK
    for path in args.images:
        img = load_image(path)
        s = header_summary(img, _manifest_for(args, path))
        if args.json:
            print(json.dumps(s, indent=2))
            continue
        h = s.get("header")
        print(f"{path} ({img.kind}, {len(img.data)} bytes from 0x{img.base:08x})")
        if h is None:
            print("  no header: " + "; ".join(s["messages"]))
            rc = EXIT_BAD
            continue
        flags = [n for n, b in (("stamped", FLAG_STAMPED), ("git-unknown", FLAG_GIT_UNKNOWN),
                                ("git-dirty", FLAG_GIT_DIRTY)) if h["flags"] & b]
        rows = [
            ("magic", f"{h['magic']}" + (" (JOIN)" if int(h["magic"], 16) == MAGIC else
                                         " (not a joint image)")),
            ("header", f"version {h['header_version']}, {h['header_size']} bytes at "
                       f"offset 0x{HEADER_OFFSET:x}"),
            ("firmware version", h["firmware_version"]),
            ("board", h["board"]),
            ("target", f"DEV_ID 0x{h['target_devid']:03x} "
                       f"({DEVIDS.get(h['target_devid'], 'unknown')}), CPU part 0x"
                       f"{h['cpu_partno']:03x} ({PARTNOS.get(h['cpu_partno'], 'unknown')})"),
            ("backend", f"{h['backend']} ({h['backend_name']})"),
            ("core API", h["core_api"]),
            ("load address", h["load_address"]),
            ("image length", f"{h['image_length']} bytes"),
            ("crc32", h["crc32"]),
            ("git", h["git_sha1"] + ("  [unknown]" if h["git_unknown"] else "") +
                    ("  [dirty]" if h["git_dirty"] else "")),
            ("flags", f"0x{h['flags']:02x} ({', '.join(flags) or 'none'})"),
            ("verify", "OK" if s["valid"] else "; ".join(s["messages"])),
        ]
        for k, v in rows:
            print(f"  {k:17s} {v}")
        if not s["valid"]:
            rc = EXIT_BAD
    return rc


def cmd_verify(args) -> int:
    rc = EXIT_OK
    first: Image | None = None
    for path in args.images:
        img = load_image(path)
        ok, msgs, _ = check_with_manifest(img, _manifest_for(args, path))
        out = sys.stdout if ok else sys.stderr
        for m in msgs:
            print(("" if ok else "fwimage: FAIL ") + m, file=out)
        if not ok:
            rc = EXIT_BAD
            continue
        if args.same:
            if first is None:
                first = img
            elif first.base != img.base or first.data != img.data:
                print(f"fwimage: FAIL {path}: not the same image as {first.path}", file=sys.stderr)
                rc = EXIT_BAD
    return rc


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="fwimage.py", description=__doc__.split("\n\n")[0],
        epilog="Image header, payload and CRC: see firmware/boards/README.md.")
    sub = p.add_subparsers(dest="cmd", required=True, metavar="COMMAND")

    s = sub.add_parser(
        "stamp", help="write length, git hash, flags and CRC into the image header",
        description="Stamp an image: image_length = size of the image, git SHA-1 and flags, then "
                    "the CRC-32 of the payload. An ELF is patched in its .image_header section "
                    "and the .bin/.hex are derived from it (objcopy), then all are re-read and "
                    "compared.")
    s.add_argument("image", help="unstamped image (.elf, .bin or .hex)")
    s.add_argument("-o", "--output", help="stamped image (default: in place); same format")
    s.add_argument("--bin", help="also write the stamped image as raw binary here")
    s.add_argument("--hex", help="also write the stamped image as Intel HEX here")
    s.add_argument("--objcopy", help="objcopy used to derive .bin/.hex from an ELF "
                                     "(default: arm-none-eabi-objcopy on PATH, else built-in)")
    s.add_argument("--repo", default=".", help="git checkout the hash is read from (default .)")
    s.add_argument("--git-sha", help="use this 40-hex-digit SHA-1 instead of asking git "
                                     "('none' = unknown)")
    s.add_argument("--dirty", action="store_true", help="with --git-sha: mark the tree dirty")
    s.add_argument("--fw-version", help="fail unless the header carries this major.minor.patch")
    s.add_argument("-q", "--quiet", action="store_true", help="print nothing on success")
    s.set_defaults(func=cmd_stamp)

    i = sub.add_parser("info", help="print the header fields",
                       description="Print the image header of each IMAGE human-readably "
                                   "(exit 1 if an image does not verify).")
    i.add_argument("images", nargs="+", metavar="IMAGE", help=".elf, .bin or .hex")
    i.add_argument("--json", action="store_true", help="machine-readable output")
    _manifest_options(i)
    i.set_defaults(func=cmd_info)

    v = sub.add_parser(
        "verify", help="check magic, header version, length and CRC",
        description="Exit 0 if every IMAGE has the right magic, header version, length and "
                    "CRC and, where a build manifest is found, is the image the manifest lists "
                    "under its file name (board, backend, length, CRC); otherwise name what is "
                    "wrong (bad magic, truncated, length mismatch, CRC mismatch with expected "
                    "and actual, swapped images) and exit 1. Exit 2 if a file cannot be read as "
                    "an image at all (a damaged or cut ELF, not Intel HEX, unreadable) or the "
                    "manifest cannot be read.")
    v.add_argument("images", nargs="+", metavar="IMAGE", help=".elf, .bin or .hex")
    v.add_argument("--same", action="store_true",
                   help="also require all IMAGEs to hold the identical image (elf/bin/hex trio)")
    _manifest_options(v)
    v.set_defaults(func=cmd_verify)
    return p


def _manifest_options(sub: argparse.ArgumentParser) -> None:
    g = sub.add_mutually_exclusive_group()
    g.add_argument("--manifest", metavar="FILE",
                   help=f"the build manifest to check each IMAGE against (default: "
                        f"{MANIFEST_NAME} in the image's folder or its parent, as "
                        f"build/firmware/{MANIFEST_NAME} for build/firmware/images/*, if any)")
    g.add_argument("--no-manifest", action="store_true",
                   help="check the images alone (the build does, before it writes the manifest)")


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        rc = args.func(args)
        sys.stdout.flush()
        return rc
    except ImageError as e:
        print(f"fwimage: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        raise
    except OSError as e:  # stdout on a full disk: the answer did not reach the caller
        print(f"fwimage: error: cannot write the output: {e.strerror or e}", file=sys.stderr)
        return EXIT_BAD


if __name__ == "__main__":
    sys.exit(main())
