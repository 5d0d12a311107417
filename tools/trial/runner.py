"""Runs one wall-push trial: the processes of a trial, supervised, into a trial folder.

In-process (`inproc`): one wb-sim process that holds the simulation, the four joint boards (the
firmware application on the in-process bus) and the planner, and writes the LCM log itself
(`--log`: every message it publishes, lossless by construction), still publishing for live tools.
vcan: lcm-logger, `candump -L` of the robot bus, four armjoint-board processes, the wb-planner
process and wb-sim, on SocketCAN vcan0 (robot bus) and vcan1 (plant bus); where the kernel has
no CAN this part runs inside the QEMU guest of tools/vcan/vcan-run (`run_inside`), the rest
(summary, analysis) on the host.

Supervision: every component runs in its own session (process group). The trial ends when
wb-sim exits; any other component exiting before that is a crash: the runner names it, stops
the others (SIGTERM, then SIGKILL after a grace period) and keeps what was logged. Ctrl-C
(SIGINT/SIGTERM to the runner) stops everything the same way. lcm-logger (vcan) is stopped last,
with SIGINT, once its log has stopped growing (it drained its receive buffer), so it flushes the
log.
"""
from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
LOG_NAME = "trial.lcmlog"
CANDUMP_NAME = "candump-robot.log"
BITRATE = 1_000_000  # robot bus [bit/s] (firmware/protocol/README.md)


class TrialError(RuntimeError):
    """A trial that could not run to its end; the message names the component."""


class TrialInterrupted(TrialError):
    """The user stopped the trial (SIGINT or SIGTERM to the runner)."""


def bin_dir() -> Path:
    return Path(os.environ.get("WB_BIN", ROOT / "build" / "host" / "bin"))


RECV_BUF_WANTED = 16 << 20  # [bytes] a few seconds of a trial's LCM traffic (~1.2 MB per s)


def recv_buf_size() -> int:
    """The UDP receive buffer the trial's LCM sockets ask for: the kernel caps SO_RCVBUF at
    net.core.rmem_max, so ask for no more than that. lcm-logger cannot slow the simulation down
    (a lockstep run publishes as fast as it computes), so its buffer is what absorbs the moments
    it is descheduled on a loaded machine; the analysis reports any gap that still happens."""
    try:
        rmem_max = int(Path("/proc/sys/net/core/rmem_max").read_text())
    except (OSError, ValueError):
        return 1 << 20
    return max(1 << 16, min(RECV_BUF_WANTED, rmem_max))


def lcm_url(port: int) -> str:
    # ttl=0: never leaves the machine; a port per trial keeps concurrent trials apart.
    return f"udpm://239.255.76.67:{port}?ttl=0&recv_buf_size={recv_buf_size()}"


def free_port() -> int:
    return random.SystemRandom().randrange(20000, 60000)


def sim_args(cfg: dict) -> list[str]:
    """wb-sim's options for the trial part of a config (pushes, wall, duration, seed)."""
    t, w = cfg["trial"], cfg["wall"]
    a = ["--duration", repr(t["duration_s"]), "--seed", str(t["seed"]),
         "--state-rate", repr(cfg["sim"]["state_rate_hz"])]
    if t["stop_after_fall_s"] >= 0:
        a += ["--stop-after-fall", repr(t["stop_after_fall_s"])]
    if w["present"]:
        a += ["--wall-distance", repr(w["distance_m"]), "--wall-incline", repr(w["incline_mu"]),
              "--wall-friction", repr(w["friction"])]
        if w["yaw_deg"] != 0:
            a += ["--wall-yaw", repr(w["yaw_deg"])]
    else:
        a += ["--no-wall", "--wall-distance", repr(w["distance_m"])]
    for e in cfg["extra_wall"]:
        a += ["--extra-wall", f"distance={e['distance_m']!r},yaw_deg={e['yaw_deg']!r},"
                              f"incline={e['incline_mu']!r},friction={e['friction']!r}"]
    for p in cfg["push"]:
        d = p["direction"]
        a += ["--push", ",".join([repr(p["start_s"]), repr(p["duration_s"]), repr(p["force_n"]),
                                  repr(d[0]), repr(d[1]), repr(d[2]), p["point"]])]
    return a


def planner_args(cfg: dict) -> list[str]:
    """The planner's options (shared by wb-sim --planner internal and wb-planner)."""
    tr, s, al = cfg["trigger"], cfg["stiffness"], cfg["alpha"]
    k = s["kcd"]
    return ["--x-star", repr(tr["x_star_m"]), "--com-height", repr(tr["com_height_m"]),
            "--debounce", repr(tr["debounce_s"]),
            "--kcd", ",".join(repr(v) for v in (k[0][0], k[0][1], k[1][0], k[1][1])),
            "--k-qf", repr(s["k_qf"]), "--k-qi-max", repr(s["k_qi_max"]),
            "--k-qi-min", repr(s["k_qi_min"]), "--damping-c", repr(s["damping_c"]),
            "--method", s["method"], "--stiffness-mode", s["mode"], "--alpha-min", repr(al["min"]),
            "--alpha-rate", repr(al["rate_hz"]),
            "--arms", "on" if cfg["arms"]["enabled"] else "off",
            "--lean-source", tr["lean_source"],
            "--reach-wall", cfg["reach"]["wall"],
            "--wall-belief-offset", repr(cfg["wall"]["belief_offset_m"]),
            "--dp-reference", al["dp_reference"],
            "--predict", "on" if cfg["reach"]["predict"] else "off",
            "--replan-period", repr(cfg["reach"]["replan_period_s"]),
            "--approach-clear", "on" if cfg["reach"]["approach_clear"] else "off",
            "--rejoin", "on" if cfg["arms"]["rejoin"] else "off"]


def board_kill_args(cfg: dict) -> list[str]:
    """[faults] board_kill_* for wb-sim: the board's power (both transports)."""
    f = cfg["faults"]
    if f["board_kill_node"] == 0:
        return []
    return ["--board-kill", f"{f['board_kill_node']},{f['board_kill_s']!r},"
                            f"{f['board_restart_s']!r}"]


SIM_SUMMARY = "wb-sim-summary.json"
PLANNER_SUMMARY = "wb-planner-summary.json"


def sim_command(cfg: dict, transport: str, url: str, out: Path) -> list[str]:
    """The wb-sim command line of a trial (run_inside runs it, check_config checks it)."""
    a = [str(bin_dir() / "wb-sim"), "--lcm-url", url, "--config-text", str(out / "config.toml"),
         "--summary", str(out / "logs" / SIM_SUMMARY), "--max-speed", repr(cfg["sim"]["max_speed"])]
    a += sim_args(cfg) + board_kill_args(cfg)
    if transport == "inproc":
        # One process makes every message: it writes the log itself (--log, LCM's event-log
        # API), lossless however loaded the machine, and still publishes on `url` for live
        # tools. No lcm-logger.
        return a + ["--transport", "inproc", "--planner", "internal",
                    "--log", str(out / LOG_NAME)] + planner_args(cfg) + fault_args(cfg)
    stall = (["--stall-at", repr(cfg["faults"]["plant_stall_s"]), "--stall-for",
              repr(cfg["faults"]["plant_stall_for_s"])] if cfg["faults"]["plant_stall_s"] >= 0
             else [])
    return a + ["--transport", "vcan", "--bus", "vcan0", "--plant", "vcan1",
                "--planner", "external", "--planner-timeout", repr(VCAN_PLANNER_TIMEOUT_S)] + stall


# The planner process answers every state; in the QEMU guest (TCG, with ASan, on a loaded
# machine) one cycle with eq. 19's optimization has taken more than wb-sim's default 10 s. The
# runner supervises the process (a dead planner is named at once), so the wait is only a
# backstop for a planner alive but hung.
VCAN_PLANNER_TIMEOUT_S = 120.0


def planner_command(cfg: dict, url: str, out: Path) -> list[str]:
    """The wb-planner command line of a vcan trial."""
    return ([str(bin_dir() / "wb-planner"), "--lcm-url", url, "--bus", "vcan0", "--summary",
             str(out / "logs" / PLANNER_SUMMARY),
             "--wall-distance", repr(cfg["wall"]["distance_m"]),
             "--wall-incline", repr(cfg["wall"]["incline_mu"]),
             "--wall-yaw", repr(cfg["wall"]["yaw_deg"])] + planner_args(cfg)
            + fault_args(cfg) + planner_fault_args(cfg))


def fault_args(cfg: dict) -> list[str]:
    """[faults] for the program that holds the master's end of the robot bus (wb-sim
    in-process, wb-planner over vcan): the frame loss."""
    f = cfg["faults"]
    if f["frame_loss"] <= 0:
        return []
    return ["--frame-loss", repr(f["frame_loss"]), "--frame-loss-seed", str(f["frame_loss_seed"])]


def planner_fault_args(cfg: dict) -> list[str]:
    """[faults] planner_kill_s for the planner process (vcan): it dies at that sim time."""
    t = cfg["faults"]["planner_kill_s"]
    return ["--exit-at", repr(t)] if t >= 0 else []


# The config field behind each option of sim_args / planner_args, to name it in a refusal.
OPTION_FIELDS = {
    "--duration": "trial.duration_s", "--seed": "trial.seed", "--state-rate": "sim.state_rate_hz",
    "--stop-after-fall": "trial.stop_after_fall_s", "--wall-distance": "wall.distance_m",
    "--wall-incline": "wall.incline_mu", "--wall-friction": "wall.friction",
    "--wall-yaw": "wall.yaw_deg", "--extra-wall": "extra_wall",
    "--push": "push", "--max-speed": "sim.max_speed", "--x-star": "trigger.x_star_m",
    "--com-height": "trigger.com_height_m", "--debounce": "trigger.debounce_s",
    "--kcd": "stiffness.kcd", "--k-qf": "stiffness.k_qf", "--k-qi-max": "stiffness.k_qi_max",
    "--k-qi-min": "stiffness.k_qi_min", "--damping-c": "stiffness.damping_c",
    "--method": "stiffness.method", "--stiffness-mode": "stiffness.mode", "--alpha-min": "alpha.min", "--alpha-rate": "alpha.rate_hz",
    "--arms": "arms.enabled", "--lean-source": "trigger.lean_source",
    "--reach-wall": "reach.wall", "--wall-belief-offset": "wall.belief_offset_m",
    "--dp-reference": "alpha.dp_reference",
    "--predict": "reach.predict", "--replan-period": "reach.replan_period_s",
    "--approach-clear": "reach.approach_clear",
    "--frame-loss": "faults.frame_loss", "--frame-loss-seed": "faults.frame_loss_seed",
    "--exit-at": "faults.planner_kill_s", "--stall-at": "faults.plant_stall_s",
    "--stall-for": "faults.plant_stall_for_s", "--board-kill": "faults.board_kill_node",
    "--rejoin": "arms.rejoin",
}


class CheckError(ValueError):
    """The programs refuse the expanded config; the message names the config field."""


def check_config(cfg: dict, transport: str, out: Path) -> None:
    """Asks the trial's programs whether they accept the trial's command lines (--check: the
    programs' own rules, the one source of truth; nothing is opened, started or written).
    Run before lcm-logger starts and before the trial folder is made. CheckError names the
    config field and quotes the program."""
    url = lcm_url(0)
    cmds = [sim_command(cfg, transport, url, out)]
    if transport != "inproc":
        cmds.append(planner_command(cfg, url, out))
    for cmd in cmds:
        r = subprocess.run(cmd + ["--check"], capture_output=True, text=True,
                           stdin=subprocess.DEVNULL, timeout=120)
        if r.returncode == 0:
            continue
        prog = Path(cmd[0]).name
        msg = (r.stderr.strip() or r.stdout.strip() or f"exit status {r.returncode}")
        msg = msg.splitlines()[-1].removeprefix(f"{prog}: ")
        msg = msg.split(f" (see {prog} --help)")[0]
        field = next((f for o, f in OPTION_FIELDS.items()
                      if msg.startswith(o + ":") or msg.startswith(o + " ")
                      or msg.startswith(o + "=")), None)
        where = f"{field}: " if field else ""
        if r.returncode == 2:
            raise CheckError(f"{where}{prog} refuses it: {msg}")
        raise TrialError(f"{prog} --check failed ({r.returncode}): {msg}")


@dataclass
class Component:
    name: str
    argv: list[str]
    log: Path
    stdout: Path | None = None
    may_finish: bool = False  # exit status 0 before wb-sim ends is normal (the planner)
    proc: subprocess.Popen | None = None
    files: list = field(default_factory=list)

    def start(self) -> None:
        err = open(self.log, "wb")
        out = open(self.stdout, "wb") if self.stdout else subprocess.DEVNULL
        self.files = [err] + ([out] if self.stdout else [])
        self.proc = subprocess.Popen(self.argv, stdout=out, stderr=err, stdin=subprocess.DEVNULL,
                                     start_new_session=True)

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def describe_exit(self) -> str:
        rc = self.proc.returncode if self.proc else None
        if rc is None:
            return "still running"
        if rc < 0:
            return f"killed by signal {signal.Signals(-rc).name}"
        return f"exit status {rc}"

    def stop(self, sig: int = signal.SIGTERM, grace: float = 3.0) -> None:
        if not self.alive():
            self.close()
            return
        try:
            os.killpg(self.proc.pid, sig)
            self.proc.wait(timeout=grace)
        except (ProcessLookupError, subprocess.TimeoutExpired):
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.proc.wait()
        self.close()

    def close(self) -> None:
        for f in self.files:
            f.close()
        self.files = []

    def tail(self, n: int = 5) -> str:
        try:
            lines = self.log.read_text(errors="replace").splitlines()
        except OSError:
            return ""
        return "\n".join("    " + l for l in lines[-n:])


def _wait_for(pred, timeout: float, what: str) -> None:
    t0 = time.monotonic()
    while not pred():
        if time.monotonic() - t0 > timeout:
            raise TrialError(what)
        time.sleep(0.02)


class Supervisor:
    """Starts components, watches them, and stops all of them whatever happens."""

    def __init__(self):
        self.components: list[Component] = []

    def start(self, c: Component) -> Component:
        c.start()
        self.components.append(c)
        return c

    def check_alive(self, skip: tuple = ()) -> None:
        """Raises TrialError naming the first component that has stopped when it should not."""
        for c in self.components:
            if c in skip or c.alive() or (c.may_finish and c.proc.returncode == 0):
                continue
            raise TrialError(f"{c.name} stopped during the trial ({c.describe_exit()}); "
                             f"last lines of {c.log.name}:\n{c.tail()}")

    def stop_all(self, logger: Component | None = None, log: Path | None = None) -> None:
        for c in reversed(self.components):
            if c is not logger:
                c.stop()
        if logger is not None:
            # The publishers have stopped, but the logger may be seconds behind on a loaded
            # machine: its UDP receive buffer (recv_buf_size, up to 16 MB, a few seconds of a
            # trial) still holds the end of the trial. Stop it only once its log has stopped
            # growing (the buffer drained), never before 0.3 s (the last datagrams in flight).
            time.sleep(0.3)
            wait_log_settled(log, quiet_s=LOG_QUIET_S, limit_s=LOG_DRAIN_LIMIT_S)
            logger.stop(signal.SIGINT, grace=5.0)


LOG_QUIET_S = 0.5         # [s] no growth of the log for this long: the logger has drained
LOG_DRAIN_LIMIT_S = 30.0  # [s] at most this long (the buffer is a few seconds of traffic)


def wait_log_settled(log: Path | None, quiet_s: float, limit_s: float) -> None:
    """Returns once the file `log` has not grown for quiet_s seconds (or after limit_s)."""
    if log is None:
        return
    deadline = time.monotonic() + limit_s
    last, since = -1, time.monotonic()
    while time.monotonic() < deadline:
        try:
            size = log.stat().st_size
        except OSError:
            return
        now = time.monotonic()
        if size != last:
            last, since = size, now
        elif now - since >= quiet_s:
            return
        time.sleep(0.05)


def run_inside(cfg: dict, out: Path, transport: str, progress=None,
               sim_timeout_s: float = 3600.0, inject_kill: str | None = None,
               stopped: list | None = None, live_view: bool = False) -> dict:
    """Runs the trial's processes on this machine (for vcan: where vcan0/vcan1 are up) and
    returns the merged component summaries. Raises TrialError naming a failed component.

    inject_kill "NAME@S" (fault injection for the tests): SIGKILL the first component whose name
    starts with NAME, S wall seconds after the LCM log first holds 100 kB (a few dozen state
    messages: the trial is under way however slow the machine). `stopped`, when given, receives
    (name, exit description) of every component once all are stopped. live_view: stream the
    trial to Rerun as it runs (start_live_view)."""
    progress = progress or (lambda m: None)
    if transport != "inproc" and recv_buf_size() < 2 << 20:
        progress(f"warning: net.core.rmem_max allows only {recv_buf_size() >> 10} KiB of LCM "
                 "receive buffer: lcm-logger may drop messages on a loaded machine (raise it: "
                 "sysctl -w net.core.rmem_max=16777216)")
    kill_name, kill_after = None, 0.0
    if inject_kill:
        kill_name, _, t = inject_kill.rpartition("@")
        kill_after = float(t)
    url = lcm_url(free_port())
    sup = Supervisor()
    logs = out / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    sim_summary = logs / SIM_SUMMARY
    planner_summary = logs / PLANNER_SUMMARY
    logger = viewer = None
    interrupted = []

    def on_signal(signum, _frame):
        interrupted.append(signum)
        raise KeyboardInterrupt

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        if transport != "inproc":
            # The planner is its own process: lcm-logger records both over the LCM network.
            # (In-process, wb-sim writes the log itself: sim_command's --log.)
            logger = sup.start(Component("lcm-logger", ["lcm-logger", f"--lcm-url={url}", "-f",
                                                        "-q", str(out / LOG_NAME)],
                                         logs / "lcm-logger.log"))
            _wait_for(lambda: (out / LOG_NAME).exists() or not logger.alive(), 10,
                      "lcm-logger did not open its log within 10 s")
            sup.check_alive()
            sup.start(Component("candump", ["candump", "-L", "vcan0"], logs / "candump.log",
                                stdout=out / CANDUMP_NAME))
            boards = [sup.start(board_component(cfg, n, logs)) for n in (1, 2, 3, 4)]
            _wait_for(lambda: all(c.log.stat().st_size > 0 or not c.alive() for c in boards), 30,
                      "the board processes did not come up within 30 s")
            sup.check_alive()
            planner = sup.start(Component("wb-planner", planner_command(cfg, url, out),
                                          logs / "wb-planner.log", may_finish=True))
        viewer = start_live_view(url, logs, progress) if live_view else None
        simc = sup.start(Component("wb-sim", sim_command(cfg, transport, url, out),
                                   logs / "wb-sim.log", stdout=logs / "wb-sim.json"))
        progress(f"running ({transport}): {cfg['trial']['duration_s']} s simulated")
        t0 = time.monotonic()
        last, shown = 0.0, ""
        kill_armed_at = None
        planner_kill = cfg["faults"]["planner_kill_s"] if transport != "inproc" else -1.0
        planner_lost = False
        # [faults] board_kill (vcan): wb-sim says when the board's power goes and comes back
        power = BoardPower(cfg, logs, simc, progress) if transport != "inproc" else None
        while simc.alive():
            if power is not None:
                power.follow(sup)
            if planner_kill >= 0 and not planner_lost and not planner.alive():
                # [faults] planner_kill_s: the planner died as configured (--exit-at); tell
                # the simulation to run on without it (SIGUSR1) and let the boards' watchdog act
                planner_lost = True
                progress(f"fault injection: wb-planner died ({planner.describe_exit()}); the "
                         "trial runs on without it")
                os.kill(simc.proc.pid, signal.SIGUSR1)
            if kill_name is not None and kill_armed_at is None and \
                    (out / LOG_NAME).exists() and (out / LOG_NAME).stat().st_size >= 100_000:
                kill_armed_at = time.monotonic()
            if kill_armed_at is not None and time.monotonic() - kill_armed_at >= kill_after:
                victim = next(c for c in sup.components if c.name.startswith(kill_name))
                progress(f"fault injection: SIGKILL {victim.name}")
                os.killpg(victim.proc.pid, signal.SIGKILL)
                victim.proc.wait()
                kill_name, kill_armed_at = None, None
            sup.check_alive(skip=(simc,) + ((planner,) if planner_lost else ())
                            + (power.dead() if power is not None else ()))
            if time.monotonic() - t0 > sim_timeout_s:
                raise TrialError(f"wb-sim did not finish within {sim_timeout_s} s")
            if time.monotonic() - last > 5:
                last = time.monotonic()
                lines = simc.log.read_text(errors="replace").splitlines() if simc.log.exists() else []
                if lines and lines[-1].startswith("wb-sim: t =") and lines[-1] != shown:
                    shown = lines[-1]
                    progress(shown.removeprefix("wb-sim: "))
            time.sleep(0.05)
        if simc.proc.returncode != 0:
            raise TrialError(f"wb-sim failed ({simc.describe_exit()}):\n{simc.tail(8)}")
        # the planner process exits on the simulation's end event
        for c in sup.components:
            if c.name == "wb-planner" and not planner_lost:
                try:
                    c.proc.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    raise TrialError("wb-planner did not exit after the end of the trial") from None
                if c.proc.returncode != 0:
                    raise TrialError(f"wb-planner failed ({c.describe_exit()}):\n{c.tail(8)}")
    except KeyboardInterrupt:
        sig = signal.Signals(interrupted[0]).name if interrupted else "SIGINT"
        raise TrialInterrupted(f"interrupted ({sig}): every component stopped; the log up to here "
                         f"is in {out / LOG_NAME}") from None
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        sup.stop_all(logger, out / LOG_NAME)
        stop_live_view(viewer)
        if stopped is not None:
            stopped.extend((c.name, c.describe_exit()) for c in sup.components)
    sim_part = json.loads(sim_summary.read_text())
    if transport != "inproc":
        sim_part["planner"] = (json.loads(planner_summary.read_text())
                               if planner_summary.exists() else None)  # None: killed (fault)
    if transport != "inproc" and cfg["faults"]["plant_stall_s"] >= 0:
        sim_part["plant_stall"] = {"at_s": cfg["faults"]["plant_stall_s"],
                                   "for_s": cfg["faults"]["plant_stall_for_s"],
                                   "board_stall_ms": cfg["trial"]["board_stall_ms"],
                                   # each board's backstop entering SAFE (the guest's own
                                   # slow ticks can trip it again later: "SAFE kept")
                                   "boards_said": [l.strip() for n in (1, 2, 3, 4)
                                                   for l in _lines(logs / f"board{n}.log")
                                                   if "plant stalled" in l and "-> SAFE" in l]}
    if cfg["faults"]["board_kill_node"]:
        f = cfg["faults"]
        sim_part["board_kill"] = {"node": f["board_kill_node"], "off_s": f["board_kill_s"],
                                  "on_s": f["board_restart_s"],
                                  "how": power.said() if power is not None else
                                  "in-process: its power cut" +
                                  (", then a fresh board" if f["board_restart_s"] >= 0 else "")}
    if transport != "inproc" and cfg["faults"]["planner_kill_s"] >= 0:
        sim_part["planner_kill"] = {"at_s": cfg["faults"]["planner_kill_s"],
                                    "died": planner_lost}
    return sim_part


def start_live_view(url: str, logs: Path, progress) -> subprocess.Popen | None:
    """`make hil VIEW=1`: the Rerun live stream of this trial (tools/trial/live_rerun.py),
    subscribed before wb-sim publishes its first message. Not a supervised component: a viewer
    that fails is said, and the trial runs on."""
    ready = logs / "rerun-live.ready"
    # its messages (the viewer's URL) go to the terminal, beside the trial's own
    p = subprocess.Popen([sys.executable, "-m", "tools.trial.export_rerun", "--live", url,
                          "--ready-file", str(ready)], cwd=ROOT, stdin=subprocess.DEVNULL,
                         start_new_session=True)
    deadline = time.monotonic() + 30
    while not ready.exists() and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    if not ready.exists():
        progress("warning: the Rerun live view did not start (its messages are above); the "
                 "trial runs without it")
        stop_live_view(p)
        return None
    progress("streaming live to Rerun")
    return p


def stop_live_view(p: subprocess.Popen | None) -> None:
    """Lets the live stream finish its recording (it stops at the trial's end event; SIGTERM
    makes it finish too), then makes sure it is gone."""
    if p is None or p.poll() is not None:
        return
    try:
        p.wait(timeout=10)
    except subprocess.TimeoutExpired:
        p.terminate()
        try:
            p.wait(timeout=10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def board_component(cfg: dict, n: int, logs: Path, restart: int = 0) -> Component:
    """The armjoint-board process of node n (vcan); restart k > 0: its k-th new process after
    a [faults] board kill (its own log and stats file, the first run's are kept)."""
    board = "armjoint-board" + ("-fixed" if cfg["trial"]["backend"] == "fixed" else "")
    tag = f"-restart{restart}" if restart else ""
    return Component(f"board node {n} ({board}{', restarted' if restart else ''})",
                     [str(bin_dir() / board), "--node", str(n), "--bus", "vcan0", "--plant", "vcan1",
                      "--stats", str(logs / f"board{n}{tag}.json"),
                      "--stall-ms", str(cfg["trial"]["board_stall_ms"])],
                     logs / f"board{n}{tag}.log")


class BoardPower:
    """[faults] board_kill over vcan: follows wb-sim's log; on its "power off" line SIGKILLs the
    board's process (the simulation has already stopped its SENSOR frames and motor current, so
    the kill's wall-clock moment changes nothing simulated), on its "power on" line starts a
    new process for the node and, once it is up (its first log line: its sockets are open),
    sends SIGUSR2 so that wb-sim powers it on the next tick."""

    def __init__(self, cfg: dict, logs: Path, simc: Component, progress):
        self.cfg, self.logs, self.simc, self.progress = cfg, logs, simc, progress
        self.node = cfg["faults"]["board_kill_node"]
        self.pos, self.rest = 0, ""
        self.killed: list[Component] = []
        self.events: list[str] = []

    def _new_lines(self) -> list[str]:
        try:
            with open(self.simc.log, "rb") as f:
                f.seek(self.pos)
                data = f.read()
        except OSError:
            return []
        self.pos += len(data)
        text = self.rest + data.decode(errors="replace")
        lines = text.split("\n")
        self.rest = lines.pop()  # an unfinished line waits for its end
        return lines

    def follow(self, sup: Supervisor) -> None:
        if not self.node:
            return
        prefix = f"wb-sim: fault injection: board {self.node} power "
        for line in self._new_lines():
            if not line.startswith(prefix):
                continue
            if line.startswith(prefix + "off"):
                victim = next(c for c in reversed(sup.components)
                              if c.name.startswith(f"board node {self.node} ") and c.alive())
                self.progress(f"fault injection: board {self.node} loses power: SIGKILL "
                              f"{victim.name}")
                os.killpg(victim.proc.pid, signal.SIGKILL)
                victim.proc.wait()
                self.killed.append(victim)
                self.events.append(f"process killed ({victim.describe_exit()})")
            elif line.startswith(prefix + "on"):
                c = sup.start(board_component(self.cfg, self.node, self.logs,
                                              restart=len(self.killed)))
                _wait_for(lambda: c.log.stat().st_size > 0 or not c.alive(), 30,
                          f"{c.name} did not come up within 30 s")
                if not c.alive():
                    raise TrialError(f"{c.name} stopped as it started ({c.describe_exit()}):\n"
                                     f"{c.tail()}")
                self.progress(f"fault injection: board {self.node} powered again: {c.name} "
                              "is up")
                self.events.append(f"new process started ({c.log.name})")
                os.kill(self.simc.proc.pid, signal.SIGUSR2)

    def dead(self) -> tuple:
        return tuple(self.killed)

    def said(self) -> str:
        return "; ".join(self.events) if self.events else "no power event reached"


def _lines(path: Path) -> list[str]:
    return path.read_text(errors="replace").splitlines() if path.exists() else []


def _frame_bits():
    sys.path.insert(0, str(ROOT / "tools"))
    from can_busload import frame_bits  # noqa: E402  (tools/ is not a package)
    return frame_bits


def bus_load_from_candump(path: Path, sim_seconds: float) -> dict:
    """Robot-bus load from a candump -L log, per simulated second (the lockstep runs at any
    speed, so wall-clock timestamps mean nothing): worst-case bit stuffing per frame
    (tools/can_busload.py frame_bits)."""
    frame_bits = _frame_bits()
    frames = bits = 0
    for line in path.read_text(errors="replace").splitlines():
        parts = line.split()
        if len(parts) < 3 or "#" not in parts[2]:
            continue
        frames += 1
        bits += frame_bits(len(parts[2].split("#", 1)[1]) // 2)
    return {"source": "candump -L of vcan0", "frames": frames,
            "load": bits / max(sim_seconds, 1e-9) / BITRATE, "bitrate": BITRATE}


def bus_load_from_counts(planner: dict | None, sim_seconds: float) -> dict:
    """In-process (no bus to record): the master's frame counts, each counted as a worst-case
    8-byte frame, so an upper bound."""
    p = planner or {}
    frames = p.get("frames_sent", 0) + p.get("frames_received", 0)
    return {"source": "master frame counts, 8-byte worst case", "frames": frames,
            "load": frames * _frame_bits()(8) / max(sim_seconds, 1e-9) / BITRATE,
            "bitrate": BITRATE}
