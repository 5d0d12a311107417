#!/usr/bin/env python3
"""Decode a `candump -L` log with the protocol DBC: every frame, or a per-frame-type summary.

  tools/candump_decode.py LOG [--dbc DBC] [--frames] [--json]

Exit status 0 when every frame decodes, 1 when some do not (each is listed), 2 on bad input.
"""
import argparse
import json
import re
import sys
from pathlib import Path

import cantools

DEFAULT_DBC = Path(__file__).resolve().parents[1] / "firmware" / "protocol" / "wallbrace.dbc"
LINE = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-Fa-f]{3})#([0-9A-Fa-f]*)$")


def decode_log(lines, db):
    """Returns (decoded, failures): decoded = [(time, iface, message name, signals)],
    failures = [(line number, line, reason)]."""
    decoded, failures = [], []
    for n, line in enumerate(lines, 1):
        m = LINE.match(line.strip())
        if not m:
            failures.append((n, line, "not a candump -L line"))
            continue
        fid, data = int(m.group(3), 16), bytes.fromhex(m.group(4))
        try:
            msg = db.get_message_by_frame_id(fid)
        except KeyError:
            failures.append((n, line, f"ID 0x{fid:03X} is not in the DBC"))
            continue
        try:
            sig = db.decode_message(fid, data, decode_choices=False)
        except Exception as e:  # noqa: BLE001 - cantools raises several types
            failures.append((n, line, f"{msg.name}: {e}"))
            continue
        decoded.append((float(m.group(1)), m.group(2), msg.name, sig))
    return decoded, failures


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", help="candump -L log file")
    ap.add_argument("--dbc", default=str(DEFAULT_DBC), help="DBC (default: the protocol's)")
    ap.add_argument("--frames", action="store_true", help="print every decoded frame")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON")
    args = ap.parse_args()
    try:
        lines = Path(args.log).read_text().splitlines()
    except OSError as e:
        print(f"candump_decode: {args.log}: {e.strerror}", file=sys.stderr)
        return 2
    db = cantools.database.load_file(args.dbc)
    decoded, failures = decode_log(lines, db)
    counts = {}
    for _, iface, name, sig in decoded:
        counts[name] = counts.get(name, 0) + 1
        if args.frames:
            print(f"{iface} {name} " + " ".join(f"{k}={v:g}" for k, v in sig.items()))
    if args.json:
        print(json.dumps({"frames": len(lines), "decoded": len(decoded),
                          "failures": [{"line": n, "text": t, "reason": r}
                                       for n, t, r in failures], "by_message": counts}))
    else:
        for name in sorted(counts):
            print(f"{name:<14} {counts[name]:>7}")
        print(f"{len(decoded)} of {len(lines)} frames decoded with {Path(args.dbc).name}")
        for n, t, r in failures:
            print(f"line {n}: {r}: {t}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
