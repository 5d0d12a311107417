"""Output folders of the trial tools (run, analyze): checked before anything is started or
written, created with every failure an OutputError naming the folder (never a traceback).

The check runs without creating anything, so that bad usage leaves no trace; the creation
afterwards still catches what the check cannot see (a pseudo file system such as /proc, where
the permission bits say writable but mkdir fails) and removes what it made if the folder is
left unusable.
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path


class OutputError(ValueError):
    """An output folder that cannot be used; the message names it and says why."""


# Kernel interfaces, not storage: mkdir there fails (or worse, means something) whatever the
# permission bits say, and root passes every os.access check.
PSEUDO_FS = {"proc", "sysfs", "cgroup", "cgroup2", "devpts", "securityfs", "debugfs", "tracefs",
             "pstore", "bpf", "configfs", "fusectl", "mqueue", "efivarfs", "binfmt_misc",
             "devtmpfs"}  # /dev: device nodes, not a place for results


def _mount_of(p: Path) -> tuple[str, str, set] | None:
    """(mount point, file system type, options) of the mount holding p, from /proc/self/mounts
    (None where that cannot be read)."""
    try:
        lines = Path("/proc/self/mounts").read_text().splitlines()
    except OSError:
        return None
    best = None
    real = os.path.realpath(p)
    for line in lines:
        f = line.split()
        if len(f) < 4:
            continue
        mnt = f[1].replace("\\040", " ")
        if (real == mnt or real.startswith(mnt.rstrip("/") + "/")) and \
                (best is None or len(mnt) >= len(best[0])):
            best = (mnt, f[2], set(f[3].split(",")))
    return best


def _check_mount(out: Path, base: Path, what: str) -> None:
    m = _mount_of(base)
    if m is None:
        return
    mnt, fstype, opts = m
    if fstype in PSEUDO_FS:
        raise OutputError(f"{what} {out}: {mnt} is a {fstype} kernel file system, not storage")
    if "ro" in opts:
        raise OutputError(f"{what} {out}: {mnt} is mounted read-only")


def _nearest_existing(p: Path) -> Path:
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_output_dir(out: Path, what: str = "--out") -> None:
    """Raises OutputError if `out` cannot be (or become) a writable folder. Creates nothing."""
    try:
        _check_output_dir(out, what)
    except OSError as e:  # e.g. a name longer than the file system allows
        raise OutputError(f"{what} {out}: {e.strerror or e}") from None


# What a trial folder holds besides its config.toml (tools.trial.run writes all of them).
TRIAL_MARKERS = ("summary.json", "trial.lcmlog", "logs")


def check_replaceable(out: Path, keep: list[Path], what: str = "--out") -> None:
    """--force replaces an existing non-empty folder only if it is a trial folder (config.toml
    and one of TRIAL_MARKERS), and never one that holds the working directory, the home
    folder or any path in `keep` (the repository, the config being run). Raises OutputError
    naming why; deletes nothing."""
    real = Path(os.path.realpath(out))
    for k in [Path.cwd(), Path.home()] + keep:
        kr = Path(os.path.realpath(k))
        if kr == real or real in kr.parents:
            raise OutputError(f"{what} {out}: --force will not replace it: it holds {k}")
    if not ((real / "config.toml").is_file() and any((real / m).exists() for m in TRIAL_MARKERS)):
        raise OutputError(f"{what} {out}: --force replaces only a trial folder (config.toml with "
                          "summary.json, trial.lcmlog or logs/), and this is not one: choose "
                          "another --out")


def _check_output_dir(out: Path, what: str) -> None:
    if out.exists() and not out.is_dir():
        raise OutputError(f"{what} {out}: exists and is not a folder")
    if out.is_dir():
        if not os.access(out, os.W_OK | os.X_OK):
            raise OutputError(f"{what} {out}: the folder is not writable")
        _check_mount(out, out, what)
        return
    base = _nearest_existing(out.absolute().parent)
    if not base.is_dir():
        raise OutputError(f"{what} {out}: {base} is not a folder")
    if not os.access(base, os.W_OK | os.X_OK):
        raise OutputError(f"{what} {out}: cannot create it, {base} is not writable")
    _check_mount(out, base, what)


def make_output_dir(out: Path, what: str = "--out") -> list[Path]:
    """Creates `out` (and missing parents); returns the folders it created, outermost first
    (for remove_created). OutputError naming the folder on any failure, nothing left behind."""
    check_output_dir(out, what)
    created = []
    p = out.absolute()
    while not p.exists():
        created.insert(0, p)
        p = p.parent
    try:
        out.mkdir(parents=True, exist_ok=True)
        # the permission bits may lie (pseudo file systems, read-only mounts, root): try it
        probe = out / ".write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as e:
        remove_created(created)
        raise OutputError(f"{what} {out}: cannot write there: {e.strerror}") from None
    return created


def remove_created(created: list[Path]) -> None:
    """Removes the folders make_output_dir created (best effort: an error path)."""
    if created:
        shutil.rmtree(created[0], ignore_errors=True)
