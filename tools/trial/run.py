"""Run one wall-push trial from a config file and report it.

    python -m tools.trial.run CONFIG [--out DIR] [--transport auto|inproc|vcan|pil] [--force]
                              [--no-report] [--no-gif] [--no-viewers] [--view] [--quiet]

Checks the config completely before anything starts (a bad field stops it with a message naming
the field and what is allowed; then wb-sim --check, and for vcan wb-planner --check, on the
trial's command lines: the programs' own rules, e.g. x* beyond the wall or a K_Cd whose derived
compliance is not finite), then makes the trial folder and runs the simulation, the joint boards
and the planner (and lcm-logger over vcan; tools/trial/runner.py) and writes the trial folder:

    config.toml        the fully expanded config
    trial.lcmlog       the LCM log of the whole trial (in-process: wb-sim --log; vcan: lcm-logger)
    candump-robot.log  candump -L of the robot bus (vcan runs)
    summary.json       the outcome (fell, trigger and contact times, pitch, hand forces, the
                       optimization, alpha range, bus load, rejected frames)
    report.md          figures and metrics from the log (tools/trial/analyze.py), figures/, trial.gif
    trial.mcap         the log for Foxglove, Lichtblick, PlotJuggler (tools/trial/export_mcap.py)
    trial.rrd          the 3-D replay and time series for Rerun (tools/trial/export_rerun.py)
    logs/              every component's stderr and its own summary

Transport: `inproc` runs boards and planner inside the simulation process (in-process bus);
`vcan` runs one process per board plus the planner process on SocketCAN, natively when the
kernel has vcan, else in the QEMU guest (tools/vcan/vcan-run); `auto` (the config's default)
takes native vcan when vcan0 exists, else inproc, and says so. `pil` runs the four boards as
the Cortex-M firmware under QEMU, their CAN frames as SLCAN on a UART (tools/trial/pil.py);
trial.backend picks the target (fixed: Cortex-M3, float: Cortex-M4F).

Exit status: 0 trial run (whatever its outcome), 1 the trial could not run to its end (the
component is named; everything is stopped and what was logged is kept), 2 bad config or usage.
The default folder is trials/<name>-<date>-<time>; an existing folder is refused without --force.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

from . import config as trial_config
from . import paths, pil, runner

ROOT = runner.ROOT
SUMMARY_KEYS_SIM = ("fell", "fall_reason", "fall_time_s", "duration_s", "max_pelvis_pitch_rad",
                    "final_pelvis_pitch_rad", "max_torso_pitch_rad", "final_torso_pitch_rad",
                    "max_abs_torso_roll_rad", "final_torso_roll_rad", "max_waist_flexion_rad",
                    "max_waist_extension_rad", "peak_hand_force_N", "peak_hand_wall_force_N",
                    "physics")
SUMMARY_KEYS_PLANNER = ("theta_th_rad", "max_lean_rad", "trigger_time_s", "contact_time_s",
                        "optimization", "final_plan", "alpha_range", "alpha_in_contact",
                        "contacts_s", "rejected_frames", "decode_errors")


def _ms(t) -> str:
    """A sim time to the millisecond ('-' when there is none)."""
    return "-" if t is None else f"{t:.3f}"


def one_line(summary: dict) -> str:
    """The trial's result in one line: outcome, trigger, contacts, pitch; times in ms."""
    outcome = ("FELL (" + str(summary["fall_reason"]) + f") at {_ms(summary['fall_time_s'])} s"
               if summary["fell"] else "did not fall")
    parts = [outcome, f"trigger {_ms(summary['trigger_time_s'])} s"]
    for name, spans in (summary.get("contacts_s") or {}).items():
        if spans:
            parts.append(f"{name} hand on the wall " + ", ".join(
                f"{_ms(a)}-{_ms(b) if b is not None else 'end'}" for a, b in spans) + " s")
        else:
            parts.append(f"{name} hand never on the wall")
    parts.append(f"max torso pitch {summary['max_torso_pitch_rad']:.3f} rad, max pelvis pitch "
                 f"{summary['max_pelvis_pitch_rad']:.3f} rad")
    return "; ".join(parts)


def _say(quiet: bool):
    def p(msg: str) -> None:
        if not quiet:
            print(f"trial: {msg}", file=sys.stderr, flush=True)
    return p


def native_vcan() -> bool:
    return Path("/sys/class/net/vcan0").exists() and Path("/sys/class/net/vcan1").exists()


def resolve_transport(requested: str, say) -> str:
    if requested != "auto":
        return requested
    if native_vcan():
        say("transport auto: vcan0/vcan1 present, running over vcan")
        return "vcan"
    say("transport auto: this kernel has no vcan interfaces, running in-process "
        "(--transport vcan runs the board and planner processes in the QEMU guest)")
    return "inproc"


def make_summary(cfg: dict, transport: str, parts: dict, out: Path) -> dict:
    sim, planner = parts.get("sim") or {}, parts.get("planner") or {}
    s = {"scenario": cfg["trial"]["name"], "transport": transport}
    s.update({k: sim.get(k) for k in SUMMARY_KEYS_SIM})
    s.update({k: planner.get(k) for k in SUMMARY_KEYS_PLANNER})
    dur = sim.get("duration_s") or 0.0
    cand = out / runner.CANDUMP_NAME
    s["bus_load"] = (runner.bus_load_from_candump(cand, dur) if cand.exists()
                     else runner.bus_load_from_counts(planner, dur))
    s["frames_sent"] = planner.get("frames_sent")
    s["frames_received"] = planner.get("frames_received")
    s["master_events"] = planner.get("master_events", [])
    # [faults]: what was injected and what it did (lost frames per direction, the boards'
    # rejections are in rejected_frames, the master's view in master_events)
    loss = parts.get("frame_loss") or planner.get("frame_loss")
    faults = {}
    if loss:
        faults["frame_loss"] = loss
    if parts.get("planner_kill"):
        faults["planner_kill"] = parts["planner_kill"]
    if parts.get("plant_stall"):
        faults["plant_stall"] = parts["plant_stall"]
    if parts.get("board_kill"):
        faults["board_kill"] = parts["board_kill"]
    s["faults"] = faults or None
    s["realtime_factor"] = parts.get("realtime_factor")
    s["error"] = None
    return s


def run_section(s: dict) -> str:
    """The report's part that the log does not hold: how the trial ran (from summary.json)."""
    lines = ["", "## Run (summary.json)", "", "| item | value |", "|---|---|",
             f"| scenario | {s.get('scenario')} |", f"| transport | {s.get('transport')} |"]
    if s.get("error"):
        lines.append(f"| error | {s['error'].splitlines()[0]} |")
    b = s.get("bus_load")
    if b:
        lines.append(f"| robot-bus load | {100 * b['load']:.1f} % of {b['bitrate'] // 1000} kbit/s "
                     f"({b['frames']} frames; {b['source']}) |")
    if s.get("realtime_factor"):
        lines.append(f"| simulated seconds per wall second | {s['realtime_factor']:.3f} |")
    faults = s.get("faults") or {}
    loss = faults.get("frame_loss")
    if loss:
        tb, tm = loss["to_boards"], loss["to_master"]
        lines.append(f"| fault: robot-bus frame loss | p = {loss['p']:g} each direction (seed "
                     f"{loss['seed']}): {tb['lost']} of {tb['frames']} frames to the boards "
                     f"lost, {tm['lost']} of {tm['frames']} to the master |")
    stall = faults.get("plant_stall")
    if stall:
        lines.append(f"| fault: plant stalled | at t = {stall['at_s']:g} s for "
                     f"{stall['for_s']:g} s of wall time (boards' backstop "
                     f"{stall['board_stall_ms']} ms); {len(stall['boards_said'])} board(s) "
                     "entered SAFE on it |")
    kill = faults.get("planner_kill")
    if kill:
        lines.append(f"| fault: planner killed | at t = {kill['at_s']:g} s "
                     f"({'it died; the trial ran on without it' if kill['died'] else 'it did not die'}"
                     "; the boards' SAFE times are in the metrics) |")
    bk = faults.get("board_kill")
    if bk:
        lines.append(f"| fault: board {bk['node']} lost power | at t = {bk['off_s']:g} s, "
                     + (f"powered again at t = {bk['on_s']:g} s" if bk["on_s"] >= 0
                        else "not powered again") + f" ({bk['how']}); its rejoin is in the "
                     "master events, the times in the metrics |")
    for e in s.get("master_events") or []:
        lines.append(f"| CAN master event | {e} |")
    return "\n".join(lines + viewers_section(s.get("viewers"))) + "\n"


def viewers_section(v: dict | None) -> list[str]:
    """The report's "how to open" lines for trial.mcap and trial.rrd (summary.json's
    `viewers`, written by export_viewers)."""
    if not v:
        return []
    d = v["folder"]
    out = ["", "## Viewers", "", "| file | open it with |", "|---|---|"]
    if v.get("rrd"):
        out.append(f"| `{v['rrd']}` (Rerun: the robot in 3-D, the plots, the events) | "
                   f"`make view TRIAL={d}` (or `.venv/bin/rerun {d}/{v['rrd']}`) |")
    if v.get("mcap"):
        out.append(f"| `{v['mcap']}` (MCAP: every channel, /tf, /scene, /events"
                   + (", the CAN bus" if v.get("can") else "") + ") | "
                   f"`foxglove-studio {d}/{v['mcap']}`, `lichtblick {d}/{v['mcap']}`, "
                   f"`plotjuggler -d {d}/{v['mcap']}` or `.venv/bin/rerun {d}/{v['mcap']}` |")
    for e in v.get("errors", []):
        out.append(f"| not written | {e} |")
    return out


def export_viewers(out: Path, say) -> dict:
    """trial.mcap and trial.rrd from the complete log (and the candump log of a vcan run);
    a failed export is said and named in the report, the trial's outcome stands."""
    from . import export_mcap, export_rerun

    log = out / runner.LOG_NAME
    v: dict = {"folder": str(out), "errors": []}
    cand = out / runner.CANDUMP_NAME
    try:
        r = export_mcap.export(log, out / export_mcap.MCAP_NAME,
                               cand if cand.is_file() else None, progress=lambda m: None)
        v["mcap"], v["can"] = export_mcap.MCAP_NAME, cand.is_file()
        for w in r["warnings"]:
            say(f"trial.mcap: {w}")
        if "can_alignment" in r:
            v["can_alignment"] = r["can_alignment"]
            say(export_mcap.describe_alignment(r["can_alignment"]))
        say(f"wrote {out / export_mcap.MCAP_NAME} in {r['seconds']:.1f} s")
    except Exception as e:  # noqa: BLE001 - said and reported; the trial's results stand
        v["errors"].append(f"trial.mcap: {e}")
        say(f"trial.mcap not written: {e} (python -m tools.trial.export_mcap {out} retries)")
    try:
        r = export_rerun.export(log, out / export_rerun.RRD_NAME, progress=lambda m: None)
        v["rrd"] = export_rerun.RRD_NAME
        say(f"wrote {out / export_rerun.RRD_NAME} in {r['seconds']:.1f} s")
    except Exception as e:  # noqa: BLE001
        v["errors"].append(f"trial.rrd: {e}")
        say(f"trial.rrd not written: {e} (python -m tools.trial.export_rerun {out} retries)")
    return v


def vcan_only_settings(cfg: dict) -> list[str]:
    """What in cfg needs --transport vcan, each said with why."""
    out = []
    if cfg["trial"]["backend"] == "fixed":
        out.append('trial.backend = "fixed" needs --transport vcan (the in-process boards are '
                   "the float build)")
    if cfg["faults"]["planner_kill_s"] >= 0:
        out.append("faults.planner_kill_s needs --transport vcan (in-process the planner is part "
                   "of the simulation process)")
    if cfg["trial"]["board_stall_ms"] != trial_config.SCHEMA["trial"]["board_stall_ms"].default:
        out.append("trial.board_stall_ms needs --transport vcan (it is the board processes' "
                   "wall-clock backstop; in-process there are no board processes)")
    if cfg["faults"]["plant_stall_s"] >= 0:
        out.append("faults.plant_stall_s needs --transport vcan (in-process the boards stop with "
                   "the simulation: there is no wall clock to stall against)")
    return out


def check_folder(out: Path, force: bool, config: Path) -> None:
    """Raises OutputError if the trial folder cannot be made; creates and removes nothing.
    --force replaces only an earlier trial's folder (paths.check_replaceable)."""
    paths.check_output_dir(out)
    if out.is_dir() and any(out.iterdir()):
        if not force:
            raise paths.OutputError(f"{out} exists and is not empty: choose another --out or "
                                    "pass --force to replace it")
        paths.check_replaceable(out, keep=[ROOT, config])


def prepare_folder(out: Path, force: bool, config: Path) -> None:
    check_folder(out, force, config)
    if out.is_dir() and any(out.iterdir()):
        try:
            shutil.rmtree(out)
        except OSError as e:
            raise paths.OutputError(f"--out {out}: cannot replace it: {e.strerror or e}") from None
    paths.make_output_dir(out)


def positive_seconds(text: str) -> float:
    """--timeout: a finite number of seconds > 0."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number of seconds") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"{text}: expected a finite number of seconds > 0")
    return v


def run_vcan_guest(cfg_path: Path, out: Path, say, timeout: float,
                   inject_kill: str | None = None, view: bool = False) -> dict:
    """The process part inside tools/vcan/vcan-run (native vcan or the QEMU guest)."""
    cmd = [str(ROOT / "tools" / "vcan" / "vcan-run"), "--timeout", str(max(1, math.ceil(timeout))), "--",
           sys.executable, "-m", "tools.trial.run", str(cfg_path), "--out", str(out),
           "--transport", "vcan", "--inside"]
    if inject_kill:
        cmd += ["--inject-kill", inject_kill]
    if view:  # native vcan only (main refuses --view for the guest)
        cmd += ["--view"]
    say("starting the vcan environment (tools/vcan/vcan-run; a QEMU guest where the kernel "
        "has no CAN)")
    r = subprocess.run(cmd, cwd=ROOT, stdin=subprocess.DEVNULL)
    result = out / "logs" / "inside.json"
    if not result.exists():
        raise runner.TrialError(f"the vcan run wrote no result (vcan-run exit status "
                                f"{r.returncode}; see its messages above)")
    data = json.loads(result.read_text())
    if not data.get("ok"):
        raise runner.TrialError(data.get("error", "unknown error"))
    return data["parts"]


def main(argv: list[str] | None = None) -> int:
    doc = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="python -m tools.trial.run", description=doc[1],
                                 epilog="\n\n".join(doc[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("config", help="trial config (TOML; schema: tools/trial/config.py)")
    ap.add_argument("--out", metavar="DIR", help="trial folder (default trials/<name>-<time>)")
    ap.add_argument("--transport", choices=("auto", "inproc", "vcan", "pil"),
                    help="override the config's trial.transport")
    ap.add_argument("--force", action="store_true", help="replace an existing trial folder")
    ap.add_argument("--no-report", action="store_true", help="summary.json only, no analysis")
    ap.add_argument("--no-gif", action="store_true", help="report without the GIF animation")
    ap.add_argument("--no-viewers", action="store_true",
                    help="no trial.mcap and trial.rrd (they come with the report)")
    ap.add_argument("--view", action="store_true",
                    help="stream the trial live to Rerun (native viewer, or the web viewer's URL "
                         "printed); paces an unpaced trial at real time (sim.max_speed = 1)")
    ap.add_argument("--quiet", action="store_true", help="no progress messages")
    ap.add_argument("--timeout", type=positive_seconds, default=3600.0,
                    help="wall seconds a trial may take (default 3600)")
    ap.add_argument("--inject-kill", metavar="NAME@S", help=argparse.SUPPRESS)  # tests only
    ap.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    say = _say(args.quiet)

    try:
        cfg = trial_config.load(args.config)
    except trial_config.ConfigError as e:
        print(f"trial: config error: {e}", file=sys.stderr)
        return 2

    if args.inside:  # the process part, run by run_vcan_guest where vcan is up
        out = Path(args.out)
        result = out / "logs" / "inside.json"
        result.parent.mkdir(parents=True, exist_ok=True)
        stopped: list = []
        try:
            parts = runner.run_inside(cfg, out, "vcan", say, args.timeout, args.inject_kill,
                                      stopped, args.view)
            result.write_text(json.dumps({"ok": True, "parts": parts, "stopped": stopped}))
            return 0
        except runner.TrialError as e:
            result.write_text(json.dumps({"ok": False, "error": str(e), "stopped": stopped}))
            print(f"trial: {e}", file=sys.stderr)
            return 1

    transport = resolve_transport(args.transport or cfg["trial"]["transport"], say)
    vcan_only = (vcan_only_settings(cfg) if transport == "inproc" else
                 pil.refused_settings(vcan_only_settings(cfg)) if transport == "pil" else [])
    if vcan_only:
        print(f"trial: {vcan_only[0]}", file=sys.stderr)
        return 2
    if args.view:
        if transport == "pil" or (transport == "vcan" and not native_vcan()):
            print(f"trial: --view needs the trial's LCM traffic on this machine: --transport "
                  f"{transport} runs it {'in QEMU' if transport == 'pil' else 'in the QEMU guest'}"
                  " (view the recording afterwards: make view TRIAL=<folder>)", file=sys.stderr)
            return 2
        if cfg["sim"]["max_speed"] == 0:
            say("--view: the trial is paced at real time (sim.max_speed = 1) so it can be watched")
            cfg["sim"]["max_speed"] = 1.0
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    # trial.name is a safe file name (config.NAME_PATTERN): the default folder is in trials/
    out = Path(args.out) if args.out else ROOT / "trials" / f"{cfg['trial']['name']}-{stamp}"
    try:
        check_folder(out, args.force, Path(args.config))
    except paths.OutputError as e:
        print(f"trial: {e}", file=sys.stderr)
        return 2
    for exe in ("wb-sim", "wb-planner", "armjoint-board"):
        if not (runner.bin_dir() / exe).exists():
            print(f"trial: {runner.bin_dir() / exe} is missing: build first (make)",
                  file=sys.stderr)
            return 1
    if shutil.which("lcm-logger") is None:
        print("trial: lcm-logger is not installed (make setup installs liblcm-bin)",
              file=sys.stderr)
        return 1
    try:  # the programs' own rules on the expanded command lines, before anything starts
        runner.check_config(cfg, pil.checked_as(transport), out)
        if transport == "pil" and pil.missing(cfg["trial"]["backend"]):
            raise runner.TrialError(pil.missing(cfg["trial"]["backend"]))
    except runner.CheckError as e:
        print(f"trial: config error: {e}", file=sys.stderr)
        return 2
    except (runner.TrialError, OSError, subprocess.SubprocessError) as e:
        print(f"trial: {e}", file=sys.stderr)
        return 1
    try:
        prepare_folder(out, args.force, Path(args.config))
        (out / "config.toml").write_text(trial_config.to_toml(cfg))
    except paths.OutputError as e:
        print(f"trial: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"trial: --out {out}: cannot write the trial folder: {e.strerror}", file=sys.stderr)
        return 2
    say(f"trial '{cfg['trial']['name']}' -> {out}")

    rc = 0
    try:
        if transport in ("inproc", "pil"):
            stopped: list = []
            try:
                parts = (pil.run_pil(cfg, out, say, args.timeout, stopped) if transport == "pil"
                         else runner.run_inside(cfg, out, "inproc", say, args.timeout,
                                                args.inject_kill, stopped, args.view))
            finally:
                (out / "logs" / "stopped.json").write_text(json.dumps(stopped))
        else:
            try:
                parts = run_vcan_guest(out / "config.toml", out, say, args.timeout,
                                       args.inject_kill, args.view)
            except KeyboardInterrupt:  # vcan-run stops the guest on the same signal
                raise runner.TrialInterrupted("interrupted (SIGINT): the vcan run is stopped; "
                                              f"what was logged is in {out}") from None
        summary = make_summary(cfg, transport, parts, out)
        if transport == "pil":
            summary["pil"] = parts.get("pil")
    except runner.TrialError as e:
        print(f"trial: FAILED: {e}", file=sys.stderr)
        summary = {"scenario": cfg["trial"]["name"], "transport": transport, "error": str(e)}
        rc = 1
        if isinstance(e, runner.TrialInterrupted) and not args.no_report:
            # stopped by the user: no minutes of analysis (and GIF) after a Ctrl-C
            say(f"interrupted: not analysed (python -m tools.trial.analyze {out} does it)")
            args.no_report = True
    log = out / runner.LOG_NAME
    if not (args.no_report or args.no_viewers) and log.exists() and log.stat().st_size > 0:
        say("writing trial.mcap and trial.rrd")
        summary["viewers"] = export_viewers(out, say)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if not args.no_report and log.exists() and log.stat().st_size > 0:
        import contextlib
        import io

        from . import analyze
        say("analysing the log")
        a = (["--no-gif"] if args.no_gif else []) + (["--quiet"] if args.quiet else [])
        with contextlib.redirect_stdout(io.StringIO()):  # it prints the report path: we do
            ok = analyze.main([str(out)] + a) == 0  # its report ends with run_section
        if not ok:
            say("analysis failed (see above); summary.json is written")
    if rc == 0:
        say("done: " + one_line(summary))
        report = out / "report.md"
        print(report if report.exists() else out / "summary.json")
    return rc


if __name__ == "__main__":
    sys.exit(main())
