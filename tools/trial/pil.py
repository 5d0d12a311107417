"""Processor-in-the-loop trials (`--transport pil`): the four joint boards are the firmware
compiled for the Cortex-M (build/firmware/qemu/<combo>/pil_board.elf, `make firmware`), each
under its own qemu-system-arm, with its CAN frames as SLCAN on the emulated UART, carried by a
Unix socket to wb-sim's PIL bridge (host_sim/pil), which puts them on the in-process robot bus.

trial.backend picks the target: fixed -> Cortex-M3 (mps2-an385, fixed point), float ->
Cortex-M4F (mps2-an386, float). QEMU runs with -icount shift=0, so each board's virtual time is
its instruction count; at the end (wb-sim closes each channel with "C") each board prints its
counters and instructions per control tick on its semihosting console (QEMU's stderr,
logs/board<N>.log), which go into summary.json's "pil" entry.

Supervision is the runner's (tools/trial/runner.py Supervisor): every QEMU is a component named
"board node N (QEMU <machine>)", a board that stops during the trial is named with its log's
last lines, everything is stopped on failure or Ctrl-C, and the logs are kept.

`boards="host"` runs wb-pil-board processes (the same PIL dispatch compiled for the host) on
the same sockets instead of QEMU: the twin that tests/pil compares the QEMU boards with.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import tempfile
import time
from pathlib import Path

from . import runner

ROOT = runner.ROOT
# backend -> (firmware combo, QEMU machine)
TARGETS = {"fixed": ("m3-fixed", "mps2-an385"), "float": ("m4f-float", "mps2-an386")}
BOARD_EXIT_S = 20.0  # [s] for a board to print its counters and exit after "C"


def fw_build() -> Path:
    return Path(os.environ.get("WB_FW_BUILD", ROOT / "build" / "firmware"))


def image(backend: str) -> tuple[Path, str]:
    combo, machine = TARGETS[backend]
    return fw_build() / "qemu" / combo / "pil_board.elf", machine


def missing(backend: str, boards: str = "qemu") -> str | None:
    """What a PIL run needs and does not have, said so that it can be fixed; None when ready."""
    if boards == "host":
        exe = runner.bin_dir() / ("wb-pil-board" + ("-fixed" if backend == "fixed" else ""))
        return None if exe.exists() else f"{exe} is missing: build first (make)"
    elf, _ = image(backend)
    if shutil.which("qemu-system-arm") is None:
        return "qemu-system-arm is not installed (make setup installs qemu-system-arm)"
    if not elf.exists():
        return f"{elf} is missing: build the PIL images first (make firmware)"
    return None


def refused_settings(vcan_only: list[str]) -> list[str]:
    """What a PIL trial cannot do: the config's vcan-only settings (run.vcan_only_settings)
    but trial.backend, which picks the PIL target."""
    return [m for m in vcan_only if not m.startswith("trial.backend")]


def checked_as(transport: str) -> str:
    """The transport whose command lines runner.check_config asks about: a PIL trial's wb-sim
    command is the in-process one with the boards on sockets (sim_command)."""
    return "inproc" if transport == "pil" else transport


def qemu_command(backend: str, node: int, sock: Path) -> list[str]:
    elf, machine = image(backend)
    return ["qemu-system-arm", "-M", machine, "-icount", "shift=0", "-display", "none",
            "-monitor", "none", "-semihosting-config",
            f"enable=on,target=native,arg=node={node}",
            "-chardev", f"socket,id=s0,path={sock},server=on,wait=off",
            "-serial", "chardev:s0", "-kernel", str(elf)]


def host_command(backend: str, node: int, sock: Path) -> list[str]:
    exe = runner.bin_dir() / ("wb-pil-board" + ("-fixed" if backend == "fixed" else ""))
    return [str(exe), "--node", str(node), "--socket", str(sock)]


_FIELD = re.compile(r"(\w+)=([0-9.]+)")


def parse_console(text: str) -> dict | None:
    """The board's counters line ("PIL node=N ticks=T ... insn_per_tick=M.mm ...") as numbers."""
    for line in text.splitlines():
        if line.startswith("PIL "):
            return {k: (float(v) if "." in v else int(v)) for k, v in _FIELD.findall(line)}
    return None


_BRIDGE = re.compile(r"node (\d+): to_board (\d+) from_board (\d+) bad_lines (\d+) "
                     r"board_errors (\d+)")


def parse_bridge(text: str) -> dict:
    """The bridge's counters per node from wb-sim's log ("wb-sim: PIL bridge:" lines)."""
    out = {}
    for m in _BRIDGE.finditer(text):
        out[int(m.group(1))] = {"to_board": int(m.group(2)), "from_board": int(m.group(3)),
                                "bad_lines": int(m.group(4)), "board_errors": int(m.group(5))}
    return out


def sim_command(cfg: dict, url: str, out: Path, socks: list[Path]) -> list[str]:
    """The in-process trial's wb-sim command with the boards on the PIL sockets instead: the
    same trial, the same planner in the same process, only the boards elsewhere."""
    a = runner.sim_command(cfg, "inproc", url, out)
    i = a.index("--transport")
    a[i + 1] = "pil"
    for s in socks:
        a += ["--pil-socket", str(s)]
    return a


def run_pil(cfg: dict, out: Path, progress=None, sim_timeout_s: float = 3600.0,
            stopped: list | None = None, boards: str = "qemu") -> dict:
    """Runs a PIL trial into `out` and returns wb-sim's summary with a "pil" entry (per board:
    the board's counters and instructions per tick, the bridge's counters). Raises
    runner.TrialError naming the component that failed."""
    progress = progress or (lambda m: None)
    backend = cfg["trial"]["backend"]
    why = missing(backend, boards)
    if why:
        raise runner.TrialError(why)
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    # sun_path holds 107 bytes: the sockets go in a short temporary folder, not the trial's
    sockdir = Path(tempfile.mkdtemp(prefix="wb-pil-"))
    socks = [sockdir / f"board{n}.sock" for n in (1, 2, 3, 4)]
    sup = runner.Supervisor()
    interrupted = []

    def on_signal(signum, _frame):
        interrupted.append(signum)
        raise KeyboardInterrupt

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    _, machine = image(backend)
    label = f"QEMU {machine}" if boards == "qemu" else "wb-pil-board"
    try:
        board_cs = []
        for n, sock in zip((1, 2, 3, 4), socks):
            argv = (qemu_command if boards == "qemu" else host_command)(backend, n, sock)
            # may_finish: a board exits 0 once wb-sim has closed its channel at the end
            board_cs.append(sup.start(runner.Component(
                f"board node {n} ({label})", argv, logs / f"board{n}.log", may_finish=True)))
        runner._wait_for(lambda: all(s.exists() for s in socks) or
                         not all(c.alive() for c in board_cs), 30,
                         "the PIL boards did not open their sockets within 30 s")
        sup.check_alive()
        url = runner.lcm_url(runner.free_port())
        simc = sup.start(runner.Component("wb-sim", sim_command(cfg, url, out, socks),
                                          logs / "wb-sim.log", stdout=logs / "wb-sim.json"))
        progress(f"running (pil, {label}, {backend}): {cfg['trial']['duration_s']} s simulated")
        t0 = time.monotonic()
        while simc.alive():
            for c in board_cs:  # a board stops only once wb-sim has closed its channel ("C")
                if not c.alive() and not (c.proc.returncode == 0 and
                                          parse_console(c.log.read_text(errors="replace"))):
                    raise runner.TrialError(f"{c.name} stopped during the trial "
                                            f"({c.describe_exit()}); last lines of "
                                            f"{c.log.name}:\n{c.tail()}")
            if time.monotonic() - t0 > sim_timeout_s:
                raise runner.TrialError(f"wb-sim did not finish within {sim_timeout_s} s")
            time.sleep(0.05)
        if simc.proc.returncode != 0:
            raise runner.TrialError(f"wb-sim failed ({simc.describe_exit()}):\n{simc.tail(8)}")
        for c in board_cs:
            try:
                c.proc.wait(timeout=BOARD_EXIT_S)
            except Exception:
                raise runner.TrialError(f"{c.name} did not exit within {BOARD_EXIT_S} s of the "
                                        "end of the trial") from None
            if c.proc.returncode != 0:
                raise runner.TrialError(f"{c.name} failed at the end ({c.describe_exit()}):\n"
                                        f"{c.tail()}")
    except KeyboardInterrupt:
        sig = signal.Signals(interrupted[0]).name if interrupted else "SIGINT"
        raise runner.TrialInterrupted(f"interrupted ({sig}): every component stopped; the logs are "
                                f"in {logs}") from None
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        sup.stop_all()
        if stopped is not None:
            stopped.extend((c.name, c.describe_exit()) for c in sup.components)
        shutil.rmtree(sockdir, ignore_errors=True)
    part = json.loads((logs / runner.SIM_SUMMARY).read_text())
    bridge = parse_bridge((logs / "wb-sim.log").read_text(errors="replace"))
    part["pil"] = {"boards": boards, "backend": backend,
                   "target": f"{machine} ({TARGETS[backend][0]})" if boards == "qemu" else "host",
                   "nodes": {n: {"board": parse_console((logs / f"board{n}.log")
                                                        .read_text(errors="replace")),
                                 "bridge": bridge.get(n)} for n in (1, 2, 3, 4)}}
    return part
