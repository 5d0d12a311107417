#!/usr/bin/env python3
"""Robot-bus load at the DBC's frame rates (GenMsgCycleTime), for N active joint boards.

Frame length is the worst case with bit stuffing for a classic CAN 2.0A data frame:
  bits = 47 + 8*DLC + floor((34 + 8*DLC - 1) / 4)
(47 bits of framing, interframe space included; stuffing can hit the 34 bits from SOF to the
end of the CRC plus the data). The HIL plant bus (SENSOR/ACTUATOR frames) is not counted: on the
robot those are wires inside the board, and vcan1 has no bit rate.
"""
import argparse
import json
import sys
from pathlib import Path

import cantools

PLANT_TYPES = ("SENSOR", "ACTUATOR")


def frame_bits(dlc):
    return 47 + 8 * dlc + (34 + 8 * dlc - 1) // 4


def load(db, boards, bitrate):
    rows, total = [], 0.0
    for msg in db.messages:
        kind, idx = msg.name.rsplit("_", 1)
        if kind in PLANT_TYPES or not msg.cycle_time:
            continue
        if idx.startswith("N") and int(idx[1:]) > boards:
            continue
        if idx.startswith("G") and int(idx[1:]) >= (boards + 1) // 2:
            continue
        rate = 1000.0 / msg.cycle_time
        bps = rate * frame_bits(msg.length)
        total += bps
        rows.append((msg.name, msg.length, msg.cycle_time, rate, bps))
    return rows, total / bitrate


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--dbc", default=str(Path(__file__).resolve().parents[1] / "firmware" /
                                         "protocol" / "wallbrace.dbc"))
    ap.add_argument("--boards", type=int, default=4, help="active joint boards (default 4)")
    ap.add_argument("--bitrate", type=float, default=1e6, help="bit/s (default 1 Mbit/s)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    if not 1 <= args.boards <= 4:
        sys.exit("can_busload: --boards must be 1..4 (the DBC defines nodes 1..4)")
    db = cantools.database.load_file(args.dbc)
    rows, frac = load(db, args.boards, args.bitrate)
    if args.json:
        print(json.dumps({"boards": args.boards, "bitrate": args.bitrate, "load": frac,
                          "frames_per_s": sum(r[3] for r in rows)}))
        return 0
    print(f"{'frame':<14} {'DLC':>3} {'cycle ms':>8} {'1/s':>7} {'bit/s (worst)':>14}")
    for name, dlc, cyc, rate, bps in rows:
        print(f"{name:<14} {dlc:>3} {cyc:>8} {rate:>7.0f} {bps:>14.0f}")
    print(f"{args.boards} boards at {args.bitrate / 1e6:g} Mbit/s: "
          f"{sum(r[3] for r in rows):.0f} frames/s, load {100 * frac:.1f}% (goal <= 40%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
