"""Analyse a wall-push trial from its LCM log alone: metrics, log integrity, figures, report.

    python -m tools.trial.analyze TRIAL_DIR_OR_LOG [--out DIR] [--no-gif] [--json] [--quiet]
                                  [--force]

TRIAL_DIR_OR_LOG is a trial folder (its trial.lcmlog is read) or an lcm-logger file. Writes
DIR/report.md, DIR/analysis.json (metrics and details), DIR/figures/*.png and DIR/trial.gif;
DIR defaults to the trial folder (the log's folder). The metrics have the keys and meaning of
the trial's summary.json, recomputed from the log; when the log's folder has the trial's
summary.json, the report ends with how the trial ran (transport, faults, the CAN master's
events). An --out that holds another trial is refused without --force.

A damaged log (sequence gaps, a truncated last event, corrupted bytes) is analysed as far as it
is intact, with a warning on stderr and in the report.

Exit status: 0 analysed (also when the log is damaged), 1 the log is missing, unreadable or has
no WB_STATE message (or the generated LCM types are not found), 2 usage error (also an
output folder that cannot be written: --out naming a file, a read-only or pseudo file system).
Progress goes to stderr; stdout gets the report path, or with --json the metrics as JSON (the
report path then goes to stderr).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import lcmtypes, paths

LOG_NAME = "trial.lcmlog"


QUIET = False


def _progress(msg: str) -> None:
    if not QUIET or msg.startswith("WARNING"):
        print(f"analyze: {msg}", file=sys.stderr, flush=True)


def run_section_of(trial_dir: Path) -> str | None:
    """The report's part from the trial's summary.json (how it ran: transport, faults, master
    events), when the trial folder has a readable one; None otherwise."""
    try:
        s = json.loads((trial_dir / "summary.json").read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(s, dict):
        return None
    from .run import run_section
    try:
        return run_section(s)
    except (KeyError, TypeError, ValueError):  # a summary from another version: left out
        return None


def resolve(arg: str) -> tuple[Path, Path]:
    """(log file, default output dir) of the argument: a trial folder or a log file."""
    p = Path(arg)
    if p.is_dir():
        log = p / LOG_NAME
        if not log.exists():
            logs = sorted(p.glob("*.lcmlog"))
            if len(logs) == 1:
                log = logs[0]
        return log, p
    return p, p.parent


def main(argv: list[str] | None = None) -> int:
    doc = __doc__.split("\n\n")
    ap = argparse.ArgumentParser(prog="python -m tools.trial.analyze", description=doc[0],
                                 epilog="\n\n".join(doc[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("trial", metavar="TRIAL_DIR_OR_LOG", help="trial folder or trial.lcmlog")
    ap.add_argument("--out", metavar="DIR", help="output folder (default: the trial folder)")
    ap.add_argument("--no-gif", action="store_true", help="skip the GIF animation (the slow part)")
    ap.add_argument("--json", action="store_true",
                    help="print the metrics (summary.json keys) as JSON on stdout")
    ap.add_argument("--quiet", action="store_true", help="no progress messages (warnings stay)")
    ap.add_argument("--force", action="store_true",
                    help="write into an --out that holds another trial (its report is replaced)")
    args = ap.parse_args(argv)
    global QUIET
    QUIET = args.quiet

    log_path, default_out = resolve(args.trial)
    out = Path(args.out) if args.out else default_out
    out_what = "--out" if args.out else "the output folder (the trial's; --out chooses another)"
    try:
        paths.check_output_dir(out, out_what)  # usage first: nothing read, nothing written
    except paths.OutputError as e:
        print(f"analyze: {e}", file=sys.stderr)
        return 2
    if args.out and not args.force and (out / "summary.json").exists() and \
            out.resolve() != default_out.resolve():
        print(f"analyze: --out {out} holds another trial (its summary.json): its report would "
              "be replaced by this one's; choose another --out or pass --force", file=sys.stderr)
        return 2
    # Imported here so that --help, usage errors and a missing file answer without loading
    # numpy, and a log with nothing to analyse without loading matplotlib.
    from . import series
    from .logread import LogUnreadable

    if not log_path.exists():
        print(f"analyze: {log_path}: no such file"
              + (f" (no {LOG_NAME} in the folder)" if Path(args.trial).is_dir() else ""),
              file=sys.stderr)
        return 1
    _progress(f"reading {log_path} ({log_path.stat().st_size} bytes)")
    try:
        tr = series.load(log_path, _progress)
    except (LogUnreadable, lcmtypes.TypesNotFound) as e:
        print(f"analyze: {e}", file=sys.stderr)
        return 1
    log = tr.log
    per = ", ".join(f"{ch} {n}" for ch, n in log.counts.items() if n)
    _progress(f"{sum(log.counts.values())} messages" + (f": {per}" if per else ""))
    if not len(tr.t):
        why = "the file is empty" if log.size == 0 else log.message()
        print(f"analyze: {log_path}: no WB_STATE message could be read ({why}); nothing to "
              "analyse", file=sys.stderr)
        return 1
    from . import figures, metrics, report
    from .metrics import json_safe

    if not log.intact:
        _progress(f"WARNING: {log_path} is not intact: {log.message()}; analysing what was read")
    m = metrics.compute(tr)
    d = metrics.details(tr)
    try:
        paths.make_output_dir(out, out_what)
    except paths.OutputError as e:
        print(f"analyze: {e}", file=sys.stderr)
        return 2
    th = m["theta_th_rad"]
    figs = figures.make_all(tr, th, out, with_gif=not args.no_gif, progress=_progress)
    trial_dir = log_path.parent
    path = report.write(out, m, d, figs, run_section_of(trial_dir))
    try:
        if args.json:
            # the metrics (summary.json's keys) and how the hands met the wall (the log only)
            print(json.dumps({**m, "reach": json_safe(d["reach"])}, indent=2))
            _progress(f"report: {path}")
        else:
            print(path)
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as e:  # stdout on a full disk: the report is written, the answer is lost
        print(f"analyze: cannot write to stdout: {e.strerror or e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BrokenPipeError:  # stdout closed early (| head): not an analysis failure
        sys.stderr.close()
        sys.exit(0)
