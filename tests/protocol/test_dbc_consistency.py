"""The C codec (firmware/protocol, tables generated from the DBC) agrees with the DBC as
cantools reads it, field by field, in both directions, for every frame type, every node/group
index and the boundary values of every signal."""
import math
import os
import random
import subprocess
import sys
from pathlib import Path

import cantools
import pytest

ROOT = Path(os.environ.get("WB_ROOT", Path(__file__).resolve().parents[2]))
BUILD = Path(os.environ.get("WB_HOST_BUILD", ROOT / "build" / "host"))
TOOL = BUILD / "tests" / "proto_vectors"
DB = cantools.database.load_file(str(ROOT / "firmware" / "protocol" / "wallbrace.dbc"))


def crc8_j1850(fid, payload):
    crc = 0xFF
    for b in bytes([fid & 0xFF, (fid >> 8) & 0x07]) + payload:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def limits(sig):
    lo = sig.minimum if sig.minimum is not None else 0
    hi = sig.maximum if sig.maximum is not None else 0
    return lo, hi


def raw_limits(sig):
    """The DBC range in raw units, rounded inward (as tools/gen_can_codec.py does)."""
    lo, hi = limits(sig)
    return math.ceil(lo / sig.scale - 1e-9), math.floor(hi / sig.scale + 1e-9)


@pytest.fixture(scope="module")
def vectors():
    out = subprocess.run([str(TOOL), "encode"], capture_output=True, text=True, check=True)
    rows = [line.split() for line in out.stdout.splitlines()]
    return [(t, int(i, 16), bytes.fromhex(d), [int(v) for v in r.split(",")])
            for t, i, d, r in rows]


def test_every_type_index_and_signal_is_covered(vectors):
    probes = {}
    for t, fid, _, _ in vectors:
        probes[fid] = probes.get(fid, 0) + 1
    for msg in DB.messages:
        assert probes.get(msg.frame_id) == 5 * len(msg.signals), msg.name


def test_cantools_decodes_c_encoder_field_by_field(vectors):
    for t, fid, data, c_raw in vectors:
        msg = DB.get_message_by_frame_id(fid)
        assert len(data) == msg.length, msg.name
        raw = DB.decode_message(fid, data, scaling=False, decode_choices=False)
        phys = DB.decode_message(fid, data, decode_choices=False)
        for sig, cr in zip(msg.signals, c_raw):
            assert raw[sig.name] == cr, (msg.name, sig.name, data.hex())
            if sig.name.endswith("_CRC"):
                continue
            lo, hi = limits(sig)
            # saturating encoder: nothing outside the DBC range ever goes on the wire
            assert lo - 1e-9 <= phys[sig.name] <= hi + 1e-9, (msg.name, sig.name, phys)
            assert phys[sig.name] == pytest.approx(cr * sig.scale, abs=1e-12)
        if any(s.name.endswith("_CRC") for s in msg.signals):
            assert data[-1] == crc8_j1850(fid, data[:-1]), msg.name


def run_decoder(lines):
    out = subprocess.run([str(TOOL), "decode"], input="\n".join(lines) + "\n",
                         capture_output=True, text=True, check=True)
    return out.stdout.splitlines()


def encode_with_cantools(msg, raw):
    data = bytearray(msg.encode(raw, scaling=False, strict=False))
    if any(s.name.endswith("_CRC") for s in msg.signals):
        data[-1] = crc8_j1850(msg.frame_id, bytes(data[:-1]))
    return bytes(data)


def random_raw(rng, msg):
    raw = {}
    for s in msg.signals:
        lo, hi = raw_limits(s)
        raw[s.name] = rng.randint(lo, hi) if hi > lo else 0
    return raw


def test_c_decoder_reads_cantools_frames():
    rng = random.Random(2013)
    cases, lines = [], []
    for msg in DB.messages:
        for _ in range(200):
            raw = random_raw(rng, msg)
            data = encode_with_cantools(msg, raw)
            cases.append((msg, DB.decode_message(msg.frame_id, data, scaling=False,
                                                 decode_choices=False)))
            lines.append(f"{msg.frame_id:03X} {data.hex()}")
    for (msg, raw), got, line in zip(cases, run_decoder(lines), lines):
        parts = got.split()
        assert parts[0] == "0", (msg.name, raw, line, got)
        assert [int(v) for v in parts[1].split(",")] == [raw[s.name] for s in msg.signals]


def test_c_decoder_rejects_out_of_range_and_bad_crc():
    rng = random.Random(7)
    lines, want = [], []
    for msg in DB.messages:
        has_crc = any(s.name.endswith("_CRC") for s in msg.signals)
        for s in msg.signals:
            if s.name.endswith("_CRC"):
                continue
            lo, hi = raw_limits(s)
            top = (1 << (s.length - 1)) - 1 if s.is_signed else (1 << s.length) - 1
            if hi >= top:
                continue  # the field's bits cannot hold an out-of-range value
            raw = random_raw(rng, msg)
            raw[s.name] = hi + 1
            data = encode_with_cantools(msg, raw)
            lines.append(f"{msg.frame_id:03X} {data.hex()}")
            want.append(("5", msg.name, s.name))  # WB_REJ_RANGE
        if has_crc:
            data = bytearray(encode_with_cantools(msg, random_raw(rng, msg)))
            data[0] ^= 0x01
            lines.append(f"{msg.frame_id:03X} {bytes(data).hex()}")
            want.append(("2", msg.name, "crc"))  # WB_REJ_CRC
        short = encode_with_cantools(msg, random_raw(rng, msg))[:-1]
        lines.append(f"{msg.frame_id:03X} {short.hex()}")
        want.append(("1", msg.name, "length"))  # WB_REJ_LENGTH
    got = run_decoder(lines)
    assert len(got) == len(want)
    for g, (status, name, what) in zip(got, want):
        assert g.split()[0] == status, (name, what, g)
    assert sum(1 for w in want if w[0] == "5") >= 10


def test_frame_table_doc_is_generated_from_the_current_dbc(tmp_path):
    """firmware/protocol/FRAMES.md is the generator's output for the DBC as it is now."""
    subprocess.run([sys.executable, str(ROOT / "tools" / "gen_can_codec.py"),
                    str(ROOT / "firmware" / "protocol" / "wallbrace.dbc"), "-o", str(tmp_path)],
                   check=True)
    want = (tmp_path / "wb_can_frames.md").read_text()
    have = (ROOT / "firmware" / "protocol" / "FRAMES.md").read_text()
    assert have == want, "FRAMES.md is stale: copy build/host/gen/wb_can_frames.md over it"
