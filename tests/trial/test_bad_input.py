"""Bad input to the trial runner (tools/trial/run.py) that is refused before anything starts
(issue #12): an unsafe trial.name, an unusable --out, a config file that is not a readable UTF-8
file. Each is exit status 2 with a message naming what is wrong, no traceback, and nothing
created or changed. These need no host build: they stop before any trial process."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "tools" / "scenarios" / "paper.toml"


def run(args: list[str], cwd: Path = ROOT) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "tools.trial.run"] + args, cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=120)


def refused(r: subprocess.CompletedProcess, *needles: str) -> None:
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr, r.stderr
    for n in needles:
        assert n in r.stderr, r.stderr


def trials_listing() -> set:
    d = ROOT / "trials"
    return set(os.listdir(d)) if d.is_dir() else set()


@pytest.mark.parametrize("name", ["../../escaped", "/tmp/wb-abs-name", "a" * 300, ".hidden",
                                  "", "with space", "sub/dir", "a" * 65])
def test_unsafe_trial_name_is_refused(tmp_path, name):
    cfg = tmp_path / "c.toml"
    cfg.write_text(f'[trial]\nname = "{name}"\nduration_s = 0.2\n')
    before = trials_listing()
    r = run([str(cfg)], cwd=tmp_path)
    refused(r, "trial.name:", "1 to 64 characters of A-Z a-z 0-9 . _ -")
    assert trials_listing() == before
    assert not (ROOT.parent / "escaped").exists() and not Path("/tmp/wb-abs-name").exists()
    assert os.listdir(tmp_path) == ["c.toml"]


def test_safe_names_are_accepted():
    sys.path.insert(0, str(ROOT))
    from tools.trial.config import expand

    for name in ("paper", "a", "x" * 64, "L0.30_J16-arms", "_1"):
        assert expand({"trial": {"name": name}})["trial"]["name"] == name


def _cfg(tmp_path: Path) -> Path:
    c = tmp_path / "c.toml"
    c.write_text('[trial]\nname = "ok"\nduration_s = 0.2\n')
    return c


def test_out_is_an_existing_file(tmp_path):
    f = tmp_path / "taken"
    f.write_text("precious")
    for force in ([], ["--force"]):
        r = run([str(_cfg(tmp_path)), "--out", str(f), "--transport", "inproc"] + force)
        refused(r, f"--out {f}: exists and is not a folder")
        assert f.read_text() == "precious"


def test_out_under_a_file(tmp_path):
    f = tmp_path / "taken"
    f.write_text("precious")
    r = run([str(_cfg(tmp_path)), "--out", str(f / "trial"), "--transport", "inproc"])
    refused(r, f"--out {f / 'trial'}", "is not a folder")
    assert f.read_text() == "precious"


@pytest.mark.parametrize("out", ["/proc/wb-trial-test", "/proc/self/wb-trial-test/x",
                                 "/sys/wb-trial-test"])
def test_out_on_a_pseudo_file_system(tmp_path, out):
    r = run([str(_cfg(tmp_path)), "--out", out, "--transport", "inproc"])
    refused(r, f"--out {out}")
    assert not Path(out).exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a mode 0500 folder")
def test_out_in_a_read_only_folder(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        r = run([str(_cfg(tmp_path)), "--out", str(ro / "trial"), "--transport", "inproc"])
        refused(r, f"--out {ro / 'trial'}", "not writable")
        assert os.listdir(ro) == []
    finally:
        ro.chmod(0o700)


def test_config_not_utf8(tmp_path):
    c = tmp_path / "latin1.toml"
    c.write_bytes('[trial]\nname = "caf\u00e9"\n'.encode("latin-1"))
    r = run([str(c), "--out", str(tmp_path / "trial")])
    refused(r, f"{c}: not UTF-8 text (byte 0xe9 at offset 19, line 2)")
    assert not (tmp_path / "trial").exists()


def test_empty_config_runs_nothing(tmp_path):
    c = tmp_path / "empty.toml"
    c.write_text("")
    before = trials_listing()
    r = run([str(c)])
    refused(r, f"trial: config error: {c}: the config sets nothing")
    assert trials_listing() == before


def test_config_is_a_folder_or_missing(tmp_path):
    r = run([str(tmp_path), "--out", str(tmp_path / "trial")])
    refused(r, f"{tmp_path}: is a folder, not a config file")
    r = run([str(tmp_path / "nope.toml"), "--out", str(tmp_path / "trial")])
    refused(r, "nope.toml: no such file")
    assert os.listdir(tmp_path) == []


# ---- one validation before anything starts: the programs' --check (issue #12) ---------------

BIN = Path(os.environ.get("WB_BIN") or
           Path(os.environ.get("WB_HOST_BUILD", ROOT / "build" / "host")) / "bin").absolute()
needs_bin = pytest.mark.skipif(not (BIN / "wb-sim").exists() or not (BIN / "wb-planner").exists(),
                               reason=f"no {BIN}/wb-sim: build the host side first (make)")


def prog(name: str, args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / name)] + args, cwd=cwd, capture_output=True, text=True,
                          timeout=60, stdin=subprocess.DEVNULL)


def _cfg_text(tmp_path: Path, text: str) -> Path:
    c = tmp_path / "c.toml"
    c.write_text('[trial]\nname = "chk"\nduration_s = 2.0\n' + text)
    return c


CHECK_BAD = [
    # (config text, the field and the program's rule in the message)
    ("[stiffness]\nkcd = [[1e308, 0.0], [0.0, 1e308]]\n",
     "stiffness.kcd: wb-sim refuses it: --kcd: the entries are too large"),
    ("[stiffness]\nkcd = [[1e160, 0.0], [0.0, 1.0]]\n",
     "stiffness.kcd: wb-sim refuses it: --kcd: the entries are too large"),
    ("[trigger]\nx_star_m = 0.5\n",
     "trigger.x_star_m: wb-sim refuses it: --x-star: x* = 0.5 m must be less than the wall "
     "distance L = 0.3 m"),
    ("[wall]\ndistance_m = 0.1\n[trigger]\nx_star_m = 0.1\n",
     "trigger.x_star_m: wb-sim refuses it: --x-star: x* = 0.1 m must be less than"),
    # a belief that puts the wall inside the trigger distance: eq. 1 has no threshold
    ("[wall]\nbelief_offset_m = -0.16\n",
     "trigger.x_star_m: wb-sim refuses it: --x-star: x* = 0.15 m must be less than the believed "
     "wall distance L = 0.14 m"),
    ("[stiffness]\nkcd = [[inf, 0.0], [0.0, inf]]\n",
     "stiffness.kcd: [[inf, 0.0], [0.0, inf]] has an entry that is not finite"),
]


@needs_bin
@pytest.mark.parametrize("text,message", CHECK_BAD)
def test_runner_refuses_before_anything_starts(tmp_path, text, message):
    """Refused with exit 2 before lcm-logger starts and before the trial folder is made (these
    used to exit 1 mid-start leaving a half-made folder, or, kcd 1e308, to run and die at
    t = 1.05 s on a NaN alpha)."""
    cfg = _cfg_text(tmp_path, text)
    out = tmp_path / "trial"
    env = dict(os.environ, PYTHONPATH=str(ROOT), WB_BIN=str(BIN))
    r = subprocess.run([sys.executable, "-m", "tools.trial.run", str(cfg), "--out", str(out),
                        "--transport", "inproc"], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=60)
    refused(r, "trial: config error: " + message)
    assert "lcm-logger" not in r.stderr and "running" not in r.stderr
    assert not out.exists() and os.listdir(tmp_path) == ["c.toml"]


@needs_bin
@pytest.mark.parametrize("name", ["wb-sim", "wb-planner"])
def test_check_option_validates_only(tmp_path, name):
    base = ["--planner", "internal"] if name == "wb-sim" else ["--lcm-url", "udpm://239.255.76.67:1"]
    summary = tmp_path / "s.json"
    r = prog(name, base + ["--summary", str(summary), "--check"], tmp_path)
    assert (r.returncode, r.stdout, r.stderr) == (0, "ok\n", "")
    assert os.listdir(tmp_path) == []  # nothing written, not even the summary
    cases = [
        (["--kcd", "1e308,0,0,1e308"], "--kcd: the entries are too large"),
        (["--kcd", "1e200,0,0,1"], "--kcd: the entries are too large"),
        (["--kcd", "2000,1,0,10000"], "--kcd: not symmetric (1 != 0)"),
        (["--kcd", "2000,0,0,-1"], "--kcd: not positive definite"),
        (["--wall-distance", "0.3", "--x-star", "0.3"],
         "--x-star: x* = 0.3 m must be less than the wall distance L = 0.3 m"),
        (["--com-height", "0"], "--com-height: h = 0 must be > 0"),
    ]
    for args, message in cases:
        r = prog(name, base + args + ["--check"], tmp_path)
        assert r.returncode == 2, (args, r.stderr)
        assert r.stderr.startswith(f"{name}: {message}"), (args, r.stderr)
        assert r.stderr.endswith(f" (see {name} --help)\n") and r.stdout == ""
    # the near-overflow edge that is still a matrix the planner can use
    r = prog(name, base + ["--kcd", "1e100,0,0,1e100", "--check"], tmp_path)
    assert (r.returncode, r.stdout) == (0, "ok\n"), r.stderr


@needs_bin
def test_a_run_applies_the_same_rules(tmp_path):
    """Without --check the same rule stops wb-sim at once (exit 2), not mid-trial."""
    r = prog("wb-sim", ["--planner", "internal", "--duration", "2", "--kcd", "1e308,0,0,1e308",
                        "--summary", str(tmp_path / "s.json")], tmp_path)
    assert r.returncode == 2 and "--kcd: the entries are too large" in r.stderr
    assert os.listdir(tmp_path) == []


@needs_bin
def test_wb_sim_push_and_stop_after_fall(tmp_path):
    # a long direction is a direction (hypot, no overflow), not "zero length"
    r = prog("wb-sim", ["--push", "0.5,0.2,60,1e200,0,0", "--check"], tmp_path)
    assert (r.returncode, r.stdout) == (0, "ok\n"), r.stderr
    r = prog("wb-sim", ["--push", "0.5,0.2,60,0,0,0", "--check"], tmp_path)
    assert r.returncode == 2 and "--push: direction has zero length" in r.stderr
    # only -1 means "never stop"; other negatives are refused
    r = prog("wb-sim", ["--stop-after-fall", "-0.5", "--check"], tmp_path)
    assert r.returncode == 2
    assert "--stop-after-fall: -0.5 is negative; expected a time >= 0, or -1" in r.stderr
    for ok in ("-1", "0", "0.5"):
        r = prog("wb-sim", ["--stop-after-fall", ok, "--check"], tmp_path)
        assert (r.returncode, r.stdout) == (0, "ok\n"), (ok, r.stderr)


# ---- --force replaces only a trial folder (hostile-input review) -----------------------------

def _trial_folder(p: Path) -> Path:
    """What an earlier trial left: its config and summary."""
    p.mkdir(parents=True)
    (p / "config.toml").write_text("[trial]\nname = \"old\"\n")
    (p / "summary.json").write_text("{}")
    return p


def test_force_refuses_a_folder_that_is_not_a_trial(tmp_path):
    out = tmp_path / "notes"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    r = run([str(PAPER), "--out", str(out), "--force", "--transport", "inproc"])
    refused(r, "--force replaces only a trial folder")
    assert (out / "notes.txt").read_text() == "keep me"


@pytest.mark.parametrize("where", ["cwd", "parent_of_cwd", "holds_config"])
def test_force_never_replaces_what_holds_the_cwd_or_the_config(tmp_path, where):
    """Even a trial folder is kept when it holds the working directory (`--out .`, `x/..`) or
    the config being run: checked before anything is deleted."""
    t = _trial_folder(tmp_path / "old")
    cfg = PAPER
    cwd = ROOT
    if where == "cwd":
        out, cwd = ".", t
    elif where == "parent_of_cwd":
        (t / "logs").mkdir()
        out, cwd = "..", t / "logs"
    else:
        cfg = t / "mine.toml"
        cfg.write_text(PAPER.read_text())
        out = str(t)
    r = run([str(cfg), "--out", out, "--force", "--transport", "inproc"], cwd=cwd)
    refused(r, "--force will not replace it: it holds")
    assert (t / "summary.json").read_text() == "{}" and (t / "config.toml").exists()


@pytest.mark.parametrize("value", ["-5", "0", "nan", "inf", "soon"])
def test_timeout_must_be_a_finite_positive_number(tmp_path, value):
    out = tmp_path / "trial"
    r = run([str(PAPER), "--out", str(out), "--timeout", value, "--transport", "inproc"])
    refused(r, "--timeout")
    assert not out.exists()


def test_out_with_a_name_longer_than_the_file_system_allows(tmp_path):
    out = tmp_path / ("a" * 300)
    r = run([str(PAPER), "--out", str(out), "--transport", "inproc"])
    refused(r, "File name too long")


@pytest.mark.parametrize("make,message", [
    (lambda p: os.mkfifo(p), "not a regular file"),
    (lambda p: p.write_bytes(b"\xef\xbb\xbf[trial]\nname = \"x\"\n"), "byte-order mark"),
    (lambda p: p.write_text("foo = false\n"), "foo: unknown table"),
    (lambda p: p.write_text("trial = 0\n"), "trial: expected a table"),
    (lambda p: p.write_text("[trial]\nname = \"-rf\"\n"), "trial.name"),
    (lambda p: p.write_text("[faults]\nplant_stall_for_s = 10.0\n"),
     "faults.plant_stall_for_s: set without faults.plant_stall_s"),
    (lambda p: p.write_text("[faults]\nframe_loss_seed = 4\n"),
     "faults.frame_loss_seed: set without faults.frame_loss"),
])
def test_config_files_that_are_not_configs(tmp_path, make, message):
    cfg = tmp_path / "c.toml"
    make(cfg)
    out = tmp_path / "trial"
    r = run([str(cfg), "--out", str(out), "--transport", "inproc"])
    refused(r, message)
    assert not out.exists()
