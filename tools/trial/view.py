"""Open a trial in Rerun (`make view TRIAL=DIR`).

    python -m tools.trial.view TRIAL [--web] [--web-port N] [--grpc-port N]

TRIAL is a trial folder (its trial.rrd; written first from its trial.lcmlog when the folder has
none), or an .rrd or .mcap file. Where there is a display (DISPLAY or WAYLAND_DISPLAY) and
without --web, Rerun's native viewer opens it. Otherwise Rerun's web viewer serves it on
127.0.0.1 and the URL to open is printed (from another machine: forward both ports, e.g.
`ssh -L 9090:127.0.0.1:9090 -L 9876:127.0.0.1:9876 HOST`); it serves until Ctrl-C.

Exit status: 0 the viewer ended, 1 nothing to open (no trial.rrd or trial.lcmlog, an export
that failed, no rerun program), 2 usage.
"""
from __future__ import annotations

import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path
from urllib.parse import quote

RRD_NAME = "trial.rrd"


def say(msg: str) -> None:
    print(f"view: {msg}", file=sys.stderr, flush=True)


def rerun_exe() -> str | None:
    """The rerun program of this venv (rerun-sdk installs it beside the interpreter)."""
    return shutil.which("rerun", path=str(Path(sys.executable).parent)) or shutil.which("rerun")


def web_url(web_port: int, grpc_port: int) -> str:
    return (f"http://127.0.0.1:{web_port}/?url="
            + quote(f"rerun+http://127.0.0.1:{grpc_port}/proxy", safe=""))


def serve_web(exe: str, path: Path, web_port: int, grpc_port: int) -> subprocess.Popen:
    """`rerun --serve-web` of path on 127.0.0.1, in its own session; returns once its gRPC
    port answers (RuntimeError naming the log when it does not)."""
    p = subprocess.Popen([exe, "--bind", "127.0.0.1", "--serve-web", "--port", str(grpc_port),
                          "--web-viewer-port", str(web_port), str(path)],
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        if p.poll() is not None:
            err = p.stderr.read().decode(errors="replace").strip().splitlines()
            raise RuntimeError(f"rerun --serve-web stopped ({p.returncode}): "
                               + (err[-1] if err else "no message"))
        for port in (grpc_port, web_port):
            try:
                with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                    pass
            except OSError:
                break
        else:
            return p
        time.sleep(0.2)
    p.kill()
    raise RuntimeError("rerun --serve-web did not answer within 30 s")


def resolve(arg: str) -> Path:
    """The file to open; a folder without trial.rrd gets it exported from its log."""
    p = Path(arg)
    if p.is_dir():
        rrd = p / RRD_NAME
        if rrd.is_file():
            return rrd
        if (p / "trial.lcmlog").is_file():
            from . import export_rerun

            say(f"{p} has no {RRD_NAME}: writing it from its trial.lcmlog")
            if export_rerun.main([str(p), "--quiet"]) != 0:
                raise FileNotFoundError(f"{rrd} could not be written (see above)")
            return rrd
        raise FileNotFoundError(f"{p}: neither {RRD_NAME} nor trial.lcmlog (not a trial folder)")
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such file or folder")
    return p


def main(argv: list[str] | None = None) -> int:
    doc = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="python -m tools.trial.view", description=doc[0],
                                 epilog="\n\n".join(doc[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trial", metavar="TRIAL", nargs="?",
                    help="trial folder, or an .rrd or .mcap file")
    ap.add_argument("--web", action="store_true", help="the web viewer even with a display")
    ap.add_argument("--web-port", type=int, default=9090, help="web viewer port (default 9090)")
    ap.add_argument("--grpc-port", type=int, default=9876,
                    help="the web viewer's data port (default 9876)")
    args = ap.parse_args(argv)
    if not args.trial:
        print("view: no trial given: make view TRIAL=trials/<folder> (a folder written by make "
              "hil)", file=sys.stderr)
        return 2
    for port, opt in ((args.web_port, "--web-port"), (args.grpc_port, "--grpc-port")):
        if not 0 < port < 65536:
            print(f"view: {opt} {port}: expected a port in 1..65535", file=sys.stderr)
            return 2
    try:
        path = resolve(args.trial)
    except FileNotFoundError as e:
        print(f"view: {e}", file=sys.stderr)
        return 1
    exe = rerun_exe()
    if exe is None:
        print("view: the rerun program (pip rerun-sdk) is not installed: make setup",
              file=sys.stderr)
        return 1
    display = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    if display and not args.web:
        say(f"opening {path} in Rerun's viewer (display {display})")
        return subprocess.call([exe, str(path)])
    try:
        p = serve_web(exe, path, args.web_port, args.grpc_port)
    except RuntimeError as e:
        print(f"view: {e}", file=sys.stderr)
        return 1
    say(f"{'no display: ' if not display else ''}Rerun's web viewer serves {path}")
    print(web_url(args.web_port, args.grpc_port), flush=True)
    say("open that URL in a browser; Ctrl-C stops the viewer")
    # a SIGTERM (a test, a supervisor) stops the viewer too, through the finally below
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt))
    try:
        return p.wait()
    except KeyboardInterrupt:
        return 0
    finally:
        if p.poll() is None:
            os.killpg(p.pid, 15)
            p.wait()


if __name__ == "__main__":
    sys.exit(main())
