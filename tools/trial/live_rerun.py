"""A running trial streamed to Rerun as it happens (`python -m tools.trial.export_rerun --live
URL`, started by `tools/trial/run.py --view`, i.e. `make hil VIEW=1`).

Subscribes to every channel of the trial's LCM URL, decodes each message by its LCM fingerprint
with the generated types, and logs it with the same calls as the .rrd export
(export_rerun.Scene): the states in batches (every 0.1 s of wall time, so a 500 Hz state
channel costs a few dozen send_columns calls a second), the rest as they come. The viewer is a
process of its own so that it outlives the trial: rerun's native viewer (spawned) where there is
a display, otherwise `rerun --serve-web` on 127.0.0.1, whose URL is printed with its process id
to stop it. --save FILE writes an .rrd instead (tests/trial/test_rerun.py).
"""
from __future__ import annotations

import collections
import os
import select
import signal
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

BATCH_S = 0.1
IDLE_LIMIT_S = 600.0  # no message for this long after the first one: the trial is gone


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _start_web_viewer(say) -> str:
    """`rerun --serve-web` in its own session (it keeps the recording after the trial);
    returns the gRPC URL to log to."""
    exe = shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")
    if exe is None:
        raise RuntimeError("the rerun program (rerun-sdk) is not installed: make setup")
    grpc, web = _free_port(), _free_port()
    log = Path(tempfile.gettempdir()) / f"wallbrace-rerun-web-{grpc}.log"
    p = subprocess.Popen([exe, "--bind", "127.0.0.1", "--serve-web", "--port", str(grpc),
                          "--web-viewer-port", str(web), "--server-memory-limit", "2GB"],
                         stdin=subprocess.DEVNULL, stdout=open(log, "wb"),
                         stderr=subprocess.STDOUT, start_new_session=True)
    url = f"rerun+http://127.0.0.1:{grpc}/proxy"
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        if p.poll() is not None:
            raise RuntimeError(f"rerun --serve-web stopped ({p.returncode}); see {log}")
        try:
            with socket.create_connection(("127.0.0.1", grpc), timeout=0.5):
                break
        except OSError:
            time.sleep(0.2)
    from .view import web_url

    say(f"Rerun web viewer: {web_url(web, grpc)}  (process {p.pid}; stop it with: kill {p.pid})")
    return url


def live(url: str, save: str | None, serve: bool, ready_file: str | None, say) -> int:
    import lcm
    import numpy as np
    import rerun as rr

    from . import lcmtypes
    from .export_rerun import APP_ID, Scene, blueprint

    by_fp = lcmtypes.by_fingerprint()
    rec = rr.RecordingStream(APP_ID)
    rr.set_log_time_enabled(False, recording=rec)
    rr.set_log_tick_enabled(False, recording=rec)
    try:
        if save:
            rec.save(save, default_blueprint=blueprint())
        elif serve or not os.environ.get("DISPLAY"):
            rec.connect_grpc(_start_web_viewer(say), default_blueprint=blueprint())
        else:
            rec.spawn(default_blueprint=blueprint())
            say("streaming to Rerun's native viewer")
    except RuntimeError as e:
        say(f"WARNING: no viewer: {e}")
        return 1
    work = Path(tempfile.mkdtemp(prefix="wb-rerun-live-"))
    sc = Scene(rec, work)
    sc.static()
    pending: dict[str, list] = {"WB_STATE": [], "WB_PLANNER": [], "WB_ALPHA": []}
    cfg = [None]
    first_state = [None]
    done = [False]
    count = [0]

    inbox: collections.deque = collections.deque()

    def receive(channel, data):
        # the LCM thread only queues: decoding and logging happen in the main loop, so a slow
        # batch never leaves the socket unread (its datagrams would be dropped)
        inbox.append((channel, bytes(data)))

    def handle(channel, data):
        cls = by_fp.get(data[:8])
        if cls is None:
            return
        try:
            m = cls.decode(data)
        except Exception:  # noqa: BLE001 - a damaged datagram: the file log has the truth
            return
        count[0] += 1
        t = float(getattr(m, "utime", 0))
        if channel == "WB_CONFIG":
            cfg[0] = m
            sc.config(m)
        elif channel in pending:
            if channel == "WB_STATE" and first_state[0] is None:
                first_state[0] = m
            pending[channel].append((t, m))
            if channel == "WB_ALPHA":
                sc.ellipses(t, m)
        elif channel == "WB_PLAN":
            sc.plan(t, m)
        if channel in ("WB_EVENT", "WB_SIM_EVENT", "WB_PUSH"):
            sc.event(t, channel, m)
            if channel == "WB_SIM_EVENT" and getattr(m, "kind", "") == "end":
                done[0] = True

    def flush():
        sc.wall(cfg[0], first_state[0])
        for ch, f in (("WB_STATE", sc.states), ("WB_PLANNER", sc.statuses),
                      ("WB_ALPHA", sc.alphas)):
            if pending[ch]:
                batch, pending[ch] = pending[ch], []
                f(np.array([t for t, _ in batch]), [m for _, m in batch])

    lc = lcm.LCM(url)
    lc.subscribe(".*", receive)
    stop = threading.Event()

    def pump():
        while not stop.is_set():
            r, _, _ = select.select([lc.fileno()], [], [], 0.05)
            if r:
                lc.handle()

    rx = threading.Thread(target=pump, daemon=True)
    rx.start()
    # the runner stops us with SIGTERM after the trial: finish the recording, do not just die
    signal.signal(signal.SIGTERM, lambda *_: done.__setitem__(0, True))
    if ready_file:
        Path(ready_file).write_text("ready\n")
    say(f"listening on {url}")
    last_msg, last_flush = time.monotonic(), time.monotonic()
    try:
        while not done[0]:
            while inbox and not done[0]:
                handle(*inbox.popleft())
                last_msg = time.monotonic()
            if time.monotonic() - last_flush >= BATCH_S:
                flush()
                last_flush = time.monotonic()
            if count[0] and time.monotonic() - last_msg > IDLE_LIMIT_S:
                say("no message for 10 minutes: stopping")
                break
            time.sleep(0.01)
    except KeyboardInterrupt:
        pass
    finally:
        stop.set()
        rx.join(timeout=1)
        while inbox:
            handle(*inbox.popleft())
        flush()
        rec.flush()
        rec.disconnect()
        shutil.rmtree(work, ignore_errors=True)
    say(f"streamed {count[0]} messages" + (f" into {save}" if save else ""))
    return 0
