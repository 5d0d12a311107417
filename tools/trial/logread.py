"""Reading a trial's LCM log with LCM's own reader, and saying exactly how intact it is.

lcm.EventLog is the reference decoder of the log framing, but on damage it is silent in ways that
matter for an analysis (found by experiment with lcm 1.5.3; tests/trial/test_analyze.py pins it):

- read_next_event() returns None both at the end of the file and at the first damaged event, so
  the iterator protocol (`for ev in log`) just stops there: everything after is lost without any
  Python-level error (the C library prints a line such as "Invalid header after log data" or "Log
  event has invalid channel length: N" on stderr).
- Each read first scans forward to the next sync word 0xEDA1DA01, so calling read_next_event()
  again after a None resynchronizes by itself; the bytes it scans over are skipped silently, also
  inside a call that succeeds (a destroyed sync word makes it swallow that event unannounced).
- An event is only accepted when the 4 bytes after it are a sync word or the end of the file, so
  garbage written between two events makes the reader discard the intact event *before* it.
- A corrupted channel name raises UnicodeDecodeError out of read_next_event().
- A truncated last event (the file ends inside its header or payload) gives None.

So this module keeps calling the reader after a None, works out from byte offsets (the event
start is the first sync word at or after the position the read began at) which bytes were skipped,
salvages an intact event that the reader discarded only because of what follows it (its framing
must fit and its payload must decode with the channel's type, whose fingerprint is checked), tells
a truncated tail (a header whose event runs past the end of the file) from a corrupt one, and
decodes each channel with the generated types. LCM has no checksum: damage that keeps the framing
and the type fingerprint intact (a flipped bit inside a double) cannot be detected by anyone.
"""
from __future__ import annotations

import mmap
import os
import stat
import struct
import tempfile
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator

import lcm

from . import lcmtypes

SYNC = b"\xed\xa1\xda\x01"
HEADER = struct.Struct(">IqqII")  # sync, event number, logger timestamp, channel len, data len
HEADER_SIZE = HEADER.size  # 28

# Channel -> generated type name (package wallbrace). The one table of what a trial log holds.
CHANNEL_TYPES: dict[str, str] = {
    "WB_STATE": "robot_state_t",
    "WB_CONFIG": "trial_config_t",
    "WB_PUSH": "push_event_t",
    "WB_PLAN": "arm_plan_t",
    "WB_ALPHA": "alpha_t",
    "WB_EVENT": "planner_event_t",
    "WB_PLANNER": "planner_status_t",
    "WB_SIM_EVENT": "planner_event_t",
}


class LogUnreadable(OSError):
    """The log cannot be opened or read at all (the message names the file)."""


# Fingerprints of earlier versions of our types (the first 8 bytes of an encoded message), with
# what changed: a log written before the change does not decode with the current type. Such a
# log is refused whole with this reason (LogUnreadable), not read as damaged. Source: lcm-gen's
# Python binding of the type at the commit before the change (_get_packed_fingerprint()).
OUTDATED_FINGERPRINTS: dict[str, dict[bytes, str]] = {
    "WB_CONFIG": {
        bytes.fromhex("7396e434af3453d7"):
            "trial_config_t from before the walls at any yaw (issue 21: wall_yaw, "
            "num_extra_walls, extra_walls added 2026-12-22)",
    },
}


@dataclass
class Region:
    """Bytes [start, end) of the file that were not analysed, and why."""
    start: int
    end: int
    why: str

    @property
    def size(self) -> int:
        return self.end - self.start


@dataclass
class LogRead:
    """Everything read from one log: decoded messages per channel and the integrity findings."""
    path: Path
    size: int
    messages: dict[str, list[Any]] = field(default_factory=dict)   # decoded (or transformed)
    seqs: dict[str, list[int]] = field(default_factory=dict)       # seq of each, in file order
    counts: dict[str, int] = field(default_factory=dict)           # events read per channel
    unknown_channels: dict[str, int] = field(default_factory=dict)
    undecodable: dict[str, int] = field(default_factory=dict)      # framed but did not decode
    outdated: dict[str, str] = field(default_factory=dict)         # an older type's fingerprint
    regions: list[Region] = field(default_factory=list)            # corrupt regions skipped
    truncated: bool = False
    truncated_at: int | None = None      # offset of the incomplete last event
    truncated_missing: int | None = None  # bytes that event still needed
    salvaged: int = 0                    # intact events the reader dropped, recovered here
    reader_stderr: list[str] = field(default_factory=list)  # what the C reader printed
    gaps: dict[str, list[list[int]]] = field(default_factory=dict)
    disorder: dict[str, int] = field(default_factory=dict)  # seq not increasing (dup/reorder)
    # [after_seq, bad_seq]: one message whose seq is off while the next continues the count
    # (a damaged seq field, not lost messages)
    discontinuities: dict[str, list[list[int]]] = field(default_factory=dict)

    @property
    def corrupt_bytes_skipped(self) -> int:
        return sum(r.size for r in self.regions)

    @property
    def intact(self) -> bool:
        return not (self.truncated or self.regions or self.gaps or self.undecodable
                    or self.disorder or self.discontinuities)

    def integrity(self) -> dict:
        """The summary.json `log_integrity` object (gaps, truncated, corrupt bytes, message)."""
        return {"gaps": {ch: [list(g) for g in gs] for ch, gs in self.gaps.items()},
                "truncated": self.truncated,
                "corrupt_bytes_skipped": self.corrupt_bytes_skipped,
                "message": self.message()}

    def message(self) -> str:
        """One line saying what is wrong with the log ("intact" when nothing is)."""
        parts = []
        for ch, gs in self.gaps.items():
            n = sum(g[1] for g in gs)
            first = ", ".join(f"{g[1]} after seq {g[0]}" for g in gs[:3])
            more = f" and {len(gs) - 3} more gaps" if len(gs) > 3 else ""
            parts.append(f"{ch}: {n} messages missing ({first}{more})")
        for ch, ds in self.discontinuities.items():
            first = ", ".join(f"seq {b} after {a}" for a, b in ds[:3])
            more = f" and {len(ds) - 3} more" if len(ds) > 3 else ""
            parts.append(f"{ch}: {len(ds)} sequence discontinuit{'y' if len(ds) == 1 else 'ies'}"
                         f" ({first}{more}; the next message continues the count: a damaged "
                         "seq, no message missing)")
        for ch, n in self.disorder.items():
            parts.append(f"{ch}: {n} messages with a seq not above the previous one")
        if self.truncated:
            parts.append(f"truncated: the last event (at byte {self.truncated_at}) is incomplete, "
                         f"{self.truncated_missing} bytes missing")
        if self.regions:
            where = ", ".join(f"{r.start}..{r.end}" for r in self.regions[:3])
            more = f" and {len(self.regions) - 3} more" if len(self.regions) > 3 else ""
            parts.append(f"corrupt: {self.corrupt_bytes_skipped} bytes skipped in "
                         f"{len(self.regions)} region(s) at bytes {where}{more}")
        if self.salvaged:
            parts.append(f"{self.salvaged} intact event(s) next to corruption recovered")
        for ch, n in self.undecodable.items():
            parts.append(f"{ch}: {n} events did not decode as {CHANNEL_TYPES.get(ch, '?')}")
        return "; ".join(parts) if parts else "intact"


@contextmanager
def _captured_fd2(sink: list[str]) -> Iterator[Callable[[], Any]]:
    """Collects what the C reader writes on file descriptor 2, so it can be reported with the
    byte offsets it refers to instead of appearing as unexplained lines on the terminal. Yields
    a context-manager factory that gives fd 2 back for a moment (for progress lines)."""
    try:
        saved = os.dup(2)
    except OSError:  # no stderr at all: nothing to capture
        yield nullcontext
        return
    with tempfile.TemporaryFile() as tmp:
        @contextmanager
        def uncaptured() -> Iterator[None]:
            os.dup2(saved, 2)
            try:
                yield
            finally:
                os.dup2(tmp.fileno(), 2)

        os.dup2(tmp.fileno(), 2)
        try:
            yield uncaptured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            tmp.seek(0)
            sink.extend(l for l in tmp.read().decode(errors="replace").splitlines() if l)


def _frame_at(mm: mmap.mmap | bytes, s: int, size: int) -> tuple[str, int] | None:
    """The framing of the event starting at s: ("ok", end) when it fits in the file, ("short",
    end) when it runs past the end of the file, None when the header is not plausible."""
    if s + HEADER_SIZE > size:
        return ("short", s + HEADER_SIZE)
    _, _, _, cl, dl = HEADER.unpack_from(mm, s)
    if not (0 < cl < 1000) or dl >= 2**31:
        return None
    end = s + HEADER_SIZE + cl + dl
    return ("ok", end) if end <= size else ("short", end)


def read_log(path: str | os.PathLike,
             transform: dict[str, Callable[[Any], Any]] | None = None,
             progress: Callable[[str], None] | None = None,
             on_event: Callable[[str, int, bytes, Any], None] | None = None) -> LogRead:
    """Reads every event of an lcm-logger file, decodes the known channels and finds damage.

    transform maps a channel to a function applied to each decoded message before it is kept
    (to keep a long trial's 500 Hz state small); the message must have a `seq` field.
    on_event, when given, is called for every event kept, in file order, with its channel, the
    logger's timestamp [us], its data and the decoded message (None on an unknown channel): the
    exporters (tools/trial/export_mcap.py) need every event, unknown channels included.
    """
    p = Path(path)
    if not p.exists():
        raise LogUnreadable(f"{p}: no such file")
    if p.is_dir():
        raise LogUnreadable(f"{p}: is a directory, not a log file")
    try:
        st = p.stat()
    except OSError as e:
        raise LogUnreadable(f"{p}: {e.strerror}") from None
    if not stat.S_ISREG(st.st_mode):  # a FIFO or a device would block or never end
        raise LogUnreadable(f"{p}: not a regular file (a log is a file lcm-logger wrote)")
    size = st.st_size
    try:
        fobj = open(p, "rb")
    except OSError as e:
        raise LogUnreadable(f"{p}: {e.strerror}") from None
    wb = lcmtypes.load()
    types = {ch: getattr(wb, t) for ch, t in CHANNEL_TYPES.items()}
    transform = transform or {}
    out = LogRead(path=p, size=size)
    for ch in CHANNEL_TYPES:
        out.messages[ch], out.seqs[ch], out.counts[ch] = [], [], 0
    if size == 0:
        fobj.close()
        return out
    mm = mmap.mmap(fobj.fileno(), 0, access=mmap.ACCESS_READ)

    def stamp(start: int) -> int:
        """The logger's timestamp of the event at start (-1 when its header is not there)."""
        ok = start + HEADER_SIZE <= size and mm[start:start + 4] == SYNC
        return HEADER.unpack_from(mm, start)[2] if ok else -1

    def keep(channel: str, data: bytes, start: int, end: int) -> bool:
        """Decodes one framed event; False (and the bytes counted corrupt) when it does not."""
        out.counts[channel] = out.counts.get(channel, 0) + 1
        t = types.get(channel)
        if t is None:
            out.unknown_channels[channel] = out.unknown_channels.get(channel, 0) + 1
            if on_event:
                on_event(channel, stamp(start), data, None)
            return True
        try:
            msg = t.decode(data)
        except Exception:  # fingerprint mismatch, short buffer, bad UTF-8: all "did not decode"
            why = OUTDATED_FINGERPRINTS.get(channel, {}).get(bytes(data[:8]))
            if why:
                out.outdated.setdefault(channel, why)
            out.counts[channel] -= 1
            out.undecodable[channel] = out.undecodable.get(channel, 0) + 1
            out.regions.append(Region(start, end, f"{channel} event did not decode"))
            return False
        out.seqs[channel].append(int(msg.seq))
        if on_event:
            on_event(channel, stamp(start), data, msg)
        f = transform.get(channel)
        out.messages[channel].append(f(msg) if f else msg)
        return True

    def _salvage(s: int, end: int, pos: int) -> bool:
        """Keeps the event at [s, end) if it is intact: a known channel whose payload decodes
        (lcm's reader may have refused it only because of the bytes that follow it)."""
        _, _, _, cl, _ = HEADER.unpack_from(mm, s)
        try:
            channel = bytes(mm[s + HEADER_SIZE:s + HEADER_SIZE + cl]).decode()
        except UnicodeDecodeError:
            return False
        data = bytes(mm[s + HEADER_SIZE + cl:end])
        if channel not in types:
            return False
        try:
            types[channel].decode(data)
        except Exception:
            return False
        if s > pos:
            out.regions.append(Region(pos, s, "between intact events: damaged event(s) or garbage"))
        keep(channel, data, s, end)
        out.salvaged += 1
        return True

    try:
        log = lcm.EventLog(str(p), "r")
    except (OSError, ValueError) as e:
        mm.close()
        fobj.close()
        raise LogUnreadable(f"{p}: lcm.EventLog cannot open it: {e}") from None
    pos = 0           # end of the last event accounted for
    short_at = None   # first event since `pos` whose framing runs past the end of the file
    short_missing = 0  # the bytes it lacks
    n = 0
    with _captured_fd2(out.reader_stderr) as uncaptured:
        while True:
            before = log.tell()
            s0 = mm.find(SYNC, before)  # where lcm's reader would look for the next event
            fr0 = _frame_at(mm, s0, size) if s0 >= 0 else None
            if s0 >= 0 and (fr0 is None or fr0[0] != "ok"):
                # lcm's reader trusts the header's lengths (a data length of 0x7fffffff crashes
                # the process): an event that is implausible or runs past the end of the file
                # is handled as damage below, without it
                ev, failed = None, True
            else:
                try:
                    ev = log.read_next_event()
                    failed = ev is None
                except UnicodeDecodeError:  # corrupted channel name
                    ev, failed = None, True
            if not failed:
                s = mm.find(SYNC, before)
                fr = _frame_at(mm, s, size) if s >= 0 else None
                if s < 0 or fr is None or fr[0] != "ok":  # cannot place it: trust the reader
                    s, end = before, log.tell()
                else:
                    end = fr[1]
                if s > pos:
                    out.regions.append(Region(pos, s, "between intact events: damaged event(s) or garbage"))
                keep(ev.channel, ev.data, s, end)
                pos, short_at = max(pos, end), None
                n += 1
                if progress and n % 20000 == 0:
                    with uncaptured():
                        progress(f"{n} events, byte {end} of {size}")
                continue
            # A None (or exception): end of file, or damage at the first sync word after `before`.
            s = mm.find(SYNC, max(before, pos))
            if s < 0:
                break  # nothing left that could start an event
            fr = _frame_at(mm, s, size)
            if fr is not None and fr[0] == "ok" and _salvage(s, fr[1], pos):
                pos, short_at = fr[1], None
                log.seek(pos)
                continue
            if fr is not None and fr[0] == "short" and short_at is None:
                short_at, short_missing = s, fr[1] - size
            log.seek(s + 1)  # look for the next event after this damaged one
    if pos < size:
        if short_at is not None:
            # The file ends inside the event at short_at and no intact event follows it.
            if short_at > pos:
                out.regions.append(Region(pos, short_at, "bytes before the truncated event"))
            out.truncated, out.truncated_at = True, short_at
            out.truncated_missing = short_missing
        else:
            out.regions.append(Region(pos, size, "trailing bytes that are no event"))
    log.close()
    mm.close()
    fobj.close()
    if out.outdated:
        ch, why = next(iter(out.outdated.items()))
        raise LogUnreadable(f"{p}: its {ch} is a {why}: the log was written by an older wb-sim "
                            "and these tools read the current types only; run the trial again, "
                            "or read this log with the tools of the commit that wrote it")
    _find_gaps(out)
    return out


def _find_gaps(out: LogRead) -> None:
    """Per channel: [after_seq, missing] for each jump of seq by more than 1 (after_seq -1 when
    the channel does not start at 0), and a count of seqs that do not increase. One message
    whose seq is off (forward or back) while the next one continues from the one before it
    (prev < next <= prev + 2) is a discontinuity [after_seq, bad_seq]: its seq field is
    damaged, the message itself is there; counting it as a gap would report millions of
    messages missing and every later one as out of order."""
    for ch, seqs in out.seqs.items():
        gaps, discont, prev, dis = [], [], -1, 0
        for i, s in enumerate(seqs):
            nxt = seqs[i + 1] if i + 1 < len(seqs) else None
            if (s > prev + 1 or s < prev) and nxt is not None and prev < nxt <= prev + 2 \
                    and not prev < s < nxt:  # (s == prev: a duplicate, counted below)
                discont.append([prev, s])
                prev = nxt - 1  # it stood for prev + 1 (nxt = prev + 2) or was an extra one
                continue
            if s > prev + 1:
                gaps.append([prev, s - prev - 1])
            elif s <= prev:
                dis += 1
                continue
            prev = s
        if gaps:
            out.gaps[ch] = gaps
        if discont:
            out.discontinuities[ch] = discont
        if dis:
            out.disorder[ch] = dis
