"""The push-survival sweep (tools/trial/sweep.py): a two-impulse grid at L = 0.3 m on the local
process pool and on a Dask LocalCluster (identical results: the simulation is deterministic),
and the bad-input exit codes (checked before anything runs).

Runs wb-sim from WB_BIN (default build/host/bin); a Release build keeps this under a minute.
"""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tools.trial import runner, sweep

ROOT = Path(__file__).resolve().parents[2]
WB_SIM = runner.bin_dir() / "wb-sim"
needs_sim = pytest.mark.skipif(not WB_SIM.exists(),
                               reason=f"{WB_SIM} is missing (build the host side or set WB_BIN)")

# 2 N s: both strategies stay up; 14 N s (the paper's push, 70 N for 0.2 s): the arms hold it,
# the stabilizer alone falls onto the wall.
GRID = "2,14"
SAME_KEYS = ("wall_m", "x_star_m", "impulse_Ns", "force_N", "arms", "fell", "fall_reason",
             "fall_time_s", "max_torso_pitch_rad", "max_pelvis_pitch_rad", "max_lean_rad",
             "trigger_time_s", "contact_right_s",
             "contact_left_s", "error")


def cli(*args, timeout=300, env=None):
    return subprocess.run([sys.executable, "-m", "tools.trial.sweep", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, "WB_BIN": str(runner.bin_dir()), **(env or {})})


def check_small_grid(out: Path, r) -> list[dict]:
    assert r.returncode == 0, r.stderr
    rows = sweep.read_csv(out / "sweep.csv")
    assert [(x["impulse_Ns"], x["arms"]) for x in rows] == [
        (2.0, True), (2.0, False), (14.0, True), (14.0, False)]
    assert all(x["wall_m"] == 0.3 and x["x_star_m"] == 0.15 and x["error"] is None
               for x in rows)
    assert [x["force_N"] for x in rows] == [10.0, 10.0, 70.0, 70.0]
    fell = {(x["impulse_Ns"], x["arms"]): x["fell"] for x in rows}
    assert fell == {(2.0, True): False, (2.0, False): False,
                    (14.0, True): False, (14.0, False): True}
    arms14 = rows[2]
    assert arms14["trigger_time_s"] is not None and arms14["contact_right_s"] is not None
    assert rows[3]["fall_time_s"] is not None and rows[3]["contact_right_s"] is None
    assert rows[1]["trigger_time_s"] is None  # 2 N s: eq. 1 does not fire
    s = json.loads((out / "sweep.json").read_text())
    w = s["walls"]["0.3"]
    assert w["arms"]["largest_survived_Ns"] == 14.0
    assert w["stabilizer_only"]["largest_survived_Ns"] == 2.0
    assert w["stabilizer_only"]["max_survived_Ns"] == 2.0
    assert w["ratio"] == pytest.approx(7.0)
    assert w["trigger"]["counts"] == {"false_triggers": 0, "missed_falls": 0, "saved": 1,
                                      "too_late": 0}
    assert s["failed_trials"] == 0
    png = out / "survival.png"
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "L = 0.3 m" in r.stdout and "ratio 7.00" in r.stdout
    return rows


@needs_sim
def test_pool_and_dask_local_cluster_agree(tmp_path):
    a, b = tmp_path / "pool", tmp_path / "dask"
    ra = cli("--impulses", GRID, "--walls", "0.3", "--jobs", "2", "--out", str(a), "--quiet")
    rows_a = check_small_grid(a, ra)
    pytest.importorskip("distributed", reason="Dask distributed is not installed")
    rb = cli("--impulses", GRID, "--walls", "0.3", "--jobs", "2", "--cluster", "local",
             "--out", str(b), "--quiet")
    rows_b = check_small_grid(b, rb)
    assert [{k: x[k] for k in SAME_KEYS} for x in rows_a] == \
           [{k: x[k] for k in SAME_KEYS} for x in rows_b]
    assert "LocalCluster" in json.loads((b / "sweep.json").read_text())["executor"]
    # results are not overwritten without --force
    rc = cli("--impulses", GRID, "--out", str(a), "--quiet")
    assert rc.returncode == 2 and "--out" in rc.stderr and "--force" in rc.stderr


def test_failed_trial_is_recorded_and_counted(tmp_path):
    # a wb-sim that exits non-zero: a fake bin folder whose wb-sim is a failing script
    fake = tmp_path / "bin"
    fake.mkdir()
    # (it accepts the command line: --check, asked once per wall before anything runs, is 0)
    (fake / "wb-sim").write_text('#!/bin/sh\nfor a; do [ "$a" = --check ] && exit 0; done\n'
                                 "echo 'wb-sim: boom' >&2\nexit 3\n")
    (fake / "wb-sim").chmod(0o755)
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-m", "tools.trial.sweep", "--impulses", "2",
                        "--out", str(out), "--quiet", "--jobs", "1"], cwd=ROOT,
                       capture_output=True, text=True, timeout=120,
                       env={**os.environ, "WB_BIN": str(fake)})
    assert r.returncode == 1, r.stderr
    rows = sweep.read_csv(out / "sweep.csv")
    assert len(rows) == 2 and all("exit status 3" in x["error"] and "boom" in x["error"]
                                  for x in rows)
    s = json.loads((out / "sweep.json").read_text())
    assert s["failed_trials"] == 2
    assert s["walls"]["0.3"]["arms"]["largest_survived_Ns"] is None


@pytest.mark.parametrize("args, option", [
    (["--impulses", ""], "--impulses"),
    (["--impulses", "10:4:2"], "--impulses"),          # empty range
    (["--impulses", "-2,4"], "--impulses"),            # negative
    (["--impulses", "4:40:0"], "--impulses"),          # step
    (["--impulses", "abc"], "--impulses"),
    (["--impulses", "500"], "--impulses"),             # 2500 N > push.force_n range
    (["--walls", "0.01"], "--walls"),                  # below wall.distance_m range
    (["--walls", "0.3,3.0"], "--walls"),               # above it
    (["--walls", "x"], "--walls"),
    (["--push-duration", "0"], "--push-duration"),
    (["--duration", "0.2"], "--duration"),
    (["--jobs", "0"], "--jobs"),
    (["--base", "/nonexistent.toml"], "--base"),
])
def test_bad_input_exits_2_naming_the_option(tmp_path, args, option):
    out = tmp_path / "o"
    r = cli(*args, "--out", str(out), "--quiet", timeout=60)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert option in r.stderr, r.stderr
    assert not out.exists()  # nothing ran, nothing written


def test_grid_parsing():
    assert sweep.parse_grid("4:10:2") == [4, 6, 8, 10]
    assert sweep.parse_grid("2:6:2, 5, 4") == [2, 4, 5, 6]
    assert sweep.parse_grid("0.5:1.5:0.5") == [0.5, 1.0, 1.5]
    with pytest.raises(sweep.UsageError, match="empty"):
        sweep.parse_grid(" , ")


def test_largest_survived_is_the_unbroken_run():
    def r(j, arms, fell, error=None):
        return {"wall_m": 0.3, "x_star_m": 0.15, "impulse_Ns": j, "arms": arms,
                "strategy": "arms" if arms else "stabilizer_only", "fell": fell, "error": error}
    res = [r(2, True, False), r(4, True, True), r(6, True, False), r(8, True, True),
           r(2, False, False), r(4, False, None, error="wb-sim exit status 1"),
           r(6, False, False)]
    e = sweep.summarize(res, [0.3])["0.3"]
    assert e["arms"]["largest_survived_Ns"] == 2 and e["arms"]["max_survived_Ns"] == 6
    assert e["stabilizer_only"]["largest_survived_Ns"] == 2
    assert e["stabilizer_only"]["failed"] == 1
    assert e["ratio"] == 1.0


def test_trigger_accuracy_counts():
    """Eq. 1 judged on the control: fired on a survived push = false trigger; no fire before a
    fall = missed fall; the arms at the same push decide saved or too late."""
    def r(j, arms, fell, trig=None, fall_t=None):
        return {"wall_m": 0.3, "x_star_m": 0.15, "impulse_Ns": j, "arms": arms,
                "strategy": "arms" if arms else "stabilizer_only", "fell": fell, "error": None,
                "trigger_time_s": trig, "fall_time_s": fall_t}
    res = [r(10, False, False), r(12, False, False, trig=0.9),     # survived, fired: false
           r(14, False, True, trig=0.8, fall_t=2.0), r(14, True, False, trig=0.8),  # saved
           r(16, False, True, trig=0.7, fall_t=1.1), r(16, True, True, trig=0.7),   # too late
           r(18, False, True, trig=None, fall_t=1.0), r(18, True, True),            # missed
           r(20, False, True, trig=1.2, fall_t=1.0), r(20, True, True, trig=1.2)]   # missed
    t = sweep.summarize(res, [0.3])["0.3"]["trigger"]
    assert t["false_triggers"] == [12] and t["missed_falls"] == [18, 20]
    assert t["saved"] == [14] and t["too_late"] == [16, 18, 20]
    assert t["counts"] == {"false_triggers": 1, "missed_falls": 2, "saved": 1, "too_late": 3}


# ---------------------------------------------------------------- hostile input (refused early)

PAPER = ROOT / "tools" / "scenarios" / "paper.toml"


def row(j, arms, fell):
    """One trial's result at L = 0.3 m, as run_trial returns it (the fields summarize reads)."""
    return {"wall_m": 0.3, "x_star_m": 0.15, "impulse_Ns": j, "arms": arms,
            "strategy": "arms" if arms else "stabilizer_only", "fell": fell, "error": None}


class NoPool:
    """Stands in for LocalPool / DaskPool: a trial about to run fails the test."""
    def __init__(self, *a, **k):
        raise AssertionError("the sweep got as far as starting trials")


@pytest.fixture
def fake_bin(tmp_path, monkeypatch):
    """A WB_BIN whose wb-sim accepts every --check (and fails any real run): the checks after
    the option parsing pass without a build."""
    b = tmp_path / "fakebin"
    b.mkdir()
    (b / "wb-sim").write_text('#!/bin/sh\nfor a; do [ "$a" = --check ] && exit 0; done\n'
                              "exit 3\n")
    (b / "wb-sim").chmod(0o755)
    monkeypatch.setenv("WB_BIN", str(b))
    return b


def main_refused(monkeypatch, capsys, *args, rc=2):
    """sweep.main in-process with the executors replaced by NoPool: (exit status, stderr)."""
    monkeypatch.setattr(sweep, "LocalPool", NoPool)
    monkeypatch.setattr(sweep, "DaskPool", NoPool)
    got = sweep.main([*args, "--quiet"])
    err = capsys.readouterr().err
    assert got == rc, err
    return err


@pytest.mark.parametrize("args, expect", [
    # (5) the planned work, counted from the grid arithmetic before any list is built
    (["--impulses", "0:1e12:1"], "--impulses: 2,000,000,000,002 trials planned"),
    (["--impulses", "0:100:0.001"], "--impulses: 200,002 trials planned"),
    (["--impulses", "0:1e300:1e-6"], "--impulses: 2e+306 trials planned"),
    (["--impulses", "0:1:1e-9"], "below 1e-06 N s"),
    (["--impulses", "0:60:2", "--walls", "0.3,0.35,0.4", "--max-trials", "100"],
     "--impulses: 186 trials planned (at least 31 impulses x 3 wall(s)"),
    (["--impulses", "0:10:1,20:30:1,40:50:1", "--max-trials", "60"],
     "--impulses: 66 trials planned"),                           # counted across the ranges
    # 10 and 12 N s: the widest gap is 0..10 (nothing survived), 999,999 impulses at 1e-5
    (["--impulses", "10,12", "--refine", "1e-5"],
     "--refine: 4,000,000 trials planned (the grid's 4 and up to 3,999,996"),
    (["--impulses", "10,12", "--refine", "1e-9"], "--refine: 1e-09 is below 1e-06 N s"),
    (["--impulses", "4:40:2", "--refine", "0.01", "--max-trials", "1000"],
     "--refine: 1,634 trials planned (the grid's 38 and up to 1,596"),
    (["--max-trials", "1"], "--max-trials: 1 is not in 2..1,000,000"),
    (["--max-trials", "2000000"], "--max-trials: 2000000 is not in"),
    (["--impulses", "4", "--walls", "0.3,0.4", "--max-trials", "3"],
     "--walls: 4 trials planned"),
    (["--jobs", "100000"], "--jobs: 100000 is not in 1.."),
    # (9) the timeout
    (["--timeout", "nan"], "--timeout: 'nan' is not a number"),
    (["--timeout", "inf"], "--timeout: 'inf' is not a number"),
    (["--timeout", "1e400"], "--timeout: '1e400' is not finite"),
    (["--timeout", "0"], "--timeout: 0 s is not in (0, 86400]"),
    (["--timeout", "-5"], "--timeout: -5 s is not in"),
    (["--timeout", "1e6"], "--timeout: 1e+06 s is not in"),
    (["--connect-timeout", "0"], "--connect-timeout: 0 s is not in"),
    # (30) numbers are JSON numbers, not Python's float() / int()
    (["--impulses", "1_0"], "--impulses: '1_0' is not a number"),
    (["--impulses", "2:1_0:2"], "'1_0' is not a number"),
    (["--impulses", "0x10"], "'0x10' is not a number"),
    (["--impulses", ".5"], "'.5' is not a number"),
    (["--walls", "0.3_0"], "--walls: '0.3_0' is not a number"),
    (["--walls", "nan"], "--walls: 'nan' is not a number"),
    (["--push-duration", "2e-1_0"], "--push-duration: '2e-1_0' is not a number"),
    (["--duration", "infinity"], "--duration: 'infinity' is not a number"),
    (["--refine", "5."], "--refine: '5.' is not a number"),
    (["--jobs", "1_0"], "--jobs: '1_0' is not a whole number"),
    (["--jobs", "2.0"], "--jobs: '2.0' is not a whole number"),
    (["--max-trials", "1e4"], "--max-trials: '1e4' is not a whole number"),
])
def test_hostile_options_refused_before_anything(tmp_path, monkeypatch, capsys, fake_bin, args,
                                                 expect):
    out = tmp_path / "o"
    err = main_refused(monkeypatch, capsys, *args, "--out", str(out))
    assert expect in err
    if "trials planned" in err:  # the message says how to raise the cap
        assert "raise --max-trials" in err
    assert not out.exists()


def test_grid_is_strict_and_counted():
    assert sweep.parse_grid("1e1, 2.5e-1, 0:1:0.5") == [0.0, 0.25, 0.5, 1.0, 10.0]
    assert sweep.parse_grid(" 2 : 6 : 2 ") == [2, 4, 6]
    for bad in ("1_0", "+5", "5.", "0x10", "１0", "1e", "--1", "inf", "NaN"):
        with pytest.raises(sweep.UsageError, match="is not a number"):
            sweep.parse_grid(bad)
    # 2 walls x 2 strategies x 3 impulses = 12 trials: 12 is allowed, 11 is not
    assert sweep.parse_grid("1:3:1", walls=2, max_trials=12) == [1, 2, 3]
    with pytest.raises(sweep.UsageError, match="at least 3 impulses x 2 wall"):
        sweep.parse_grid("1:3:1", walls=2, max_trials=11)
    # duplicates count once: the same range twice is 3 impulses
    assert sweep.parse_grid("1:3:1,1:3:1,2", walls=2, max_trials=12) == [1, 2, 3]


def test_refine_is_bounded_before_and_after_the_first_pass():
    # the worst case, before anything runs: 0..10 is the widest gap of 10, 12
    assert sweep.refine_bound([10.0, 12.0], 1, 0.5) == (19 * 2 * 2, 10.0)
    assert sweep.refine_bound([0.0, 2.0, 4.0], 3, 0.5) == (3 * 3 * 2 * 2, 2.0)
    assert sweep.refine_bound([0.0, 2.0], 1, 5.0) == (0, 2.0)

    res = [row(10, True, False), row(12, True, True), row(10, False, False),
           row(12, False, True)]
    tasks = [dict(x) for x in res]

    def make(L, J):
        return [{"wall_m": L, "impulse_Ns": J, "arms": a} for a in (True, False)]
    extra = sweep.refine_tasks(res, tasks, 0.5, make)
    assert sorted({t["impulse_Ns"] for t in extra}) == [10.5, 11.0, 11.5]
    assert len(extra) == 6 <= sweep.refine_bound([10.0, 12.0], 1, 0.5)[0]
    with pytest.raises(sweep.UsageError, match="--refine: 12 more trials"):
        sweep.refine_tasks(res, tasks, 0.5, make, max_new=11)  # counted before it is built


@pytest.mark.parametrize("field, value", [
    ("faults.planner_kill_s", "0.7"),
    ("faults.plant_stall_s", "0.7"),
    ("trial.backend", '"fixed"'),
])
def test_base_with_vcan_only_settings_refused(tmp_path, monkeypatch, capsys, fake_bin, field,
                                              value):
    table, key = field.split(".")
    base = tmp_path / "base.toml"
    base.write_text(f'[{table}]\n{key} = {value}\n')
    out = tmp_path / "o"
    err = main_refused(monkeypatch, capsys, "--base", str(base), "--impulses", "4",
                       "--out", str(out))
    assert "--base: the sweep runs in-process trials" in err and field in err
    assert not out.exists()


def in_process_fault_base(tmp_path) -> Path:
    base = tmp_path / "faults.toml"
    base.write_text("[trial]\nname = \"f\"\n[faults]\nframe_loss = 0.3\nframe_loss_seed = 7\n"
                    "board_kill_node = 1\nboard_kill_s = 0.6\nboard_restart_s = 0.8\n")
    return base


def test_in_process_faults_pass_through(tmp_path):
    from tools.trial import config
    cfg = config.load(in_process_fault_base(tmp_path))
    tasks = sweep.plan(cfg, [0.3], [4.0, 14.0], 0.2, 1.5)
    assert len(tasks) == 4
    for t in tasks:
        a = t["args"]
        assert a[a.index("--frame-loss") + 1] == "0.3"
        assert a[a.index("--frame-loss-seed") + 1] == "7"
        assert a[a.index("--board-kill") + 1] == "1,0.6,0.8"
    # and without faults none of them
    a = sweep.plan(config.load(PAPER), [0.3], [4.0], 0.2, 1.5)[0]["args"]
    assert "--frame-loss" not in a and "--board-kill" not in a


@needs_sim
def test_wb_sim_accepts_the_fault_command_line(tmp_path):
    """The faults' options are real in-process wb-sim options (its own --check)."""
    from tools.trial import config
    tasks = sweep.plan(config.load(in_process_fault_base(tmp_path)), [0.3, 0.4], [14.0], 0.2, 1.5)
    sweep.check_walls([dict(t, bin=str(runner.bin_dir())) for t in tasks])  # no UsageError


@needs_sim
def test_wall_closer_than_x_star_refused_by_wb_sim_check(tmp_path, monkeypatch, capsys):
    # 0.1 m passes the schema (wall.distance_m >= 0.05) but not eq. 1 (x* = 0.15 m < L)
    monkeypatch.setenv("WB_BIN", str(runner.bin_dir()))
    out = tmp_path / "o"
    err = main_refused(monkeypatch, capsys, "--walls", "0.3,0.1", "--impulses", "4,14",
                       "--out", str(out))
    assert "--walls (eq. 1 needs x* < L): L = 0.1 m: wb-sim refuses it: --x-star" in err
    assert not out.exists()


def test_wb_sim_check_that_cannot_answer_is_exit_1(tmp_path, monkeypatch, capsys, fake_bin):
    (fake_bin / "wb-sim").write_text("#!/bin/sh\necho 'wb-sim: bad binary' >&2\nexit 5\n")
    out = tmp_path / "o"
    err = main_refused(monkeypatch, capsys, "--impulses", "4", "--out", str(out), rc=1)
    assert "wb-sim --check failed (exit status 5): bad binary" in err
    assert not out.exists()


def test_out_unusable_refused_with_the_paths_message(tmp_path, monkeypatch, capsys, fake_bin):
    afile = tmp_path / "afile"
    afile.write_text("x")
    for out, expect in [(afile / "sub", f"--out {afile / 'sub'}: {afile} is not a folder"),
                        (afile, f"--out {afile}: exists and is not a folder"),
                        (Path("/proc/wb-sweep-x"), "/proc is a proc kernel file system")]:
        err = main_refused(monkeypatch, capsys, "--impulses", "4", "--out", str(out))
        assert expect in err
    assert afile.read_text() == "x" and not Path("/proc/wb-sweep-x").exists()


def test_cluster_refused_or_unreachable_leaves_no_folder(tmp_path, monkeypatch, capsys,
                                                         fake_bin):
    pytest.importorskip("distributed", reason="Dask distributed is not installed")
    monkeypatch.setattr(sweep, "LocalPool", NoPool)  # DaskPool is the real one here
    out = tmp_path / "o"
    assert sweep.main(["--impulses", "4", "--cluster", "tcp://", "--out", str(out),
                       "--quiet"]) == 2
    assert "--cluster: 'tcp://': missing port number" in capsys.readouterr().err
    assert sweep.main(["--impulses", "4", "--cluster", "tcp://127.0.0.1:99999", "--out",
                       str(out), "--quiet"]) == 2
    assert "--cluster: 'tcp://127.0.0.1:99999': port 99999 is not in" in capsys.readouterr().err
    # nobody at the address: one message, exit 1, no folder (a subprocess: a Client that
    # failed to connect is not something to leave in the test process)
    r = cli("--impulses", "4", "--cluster", "tcp://127.0.0.1:1", "--connect-timeout", "2",
            "--out", str(out), "--quiet", timeout=60, env={"WB_BIN": str(fake_bin)})
    assert r.returncode == 1, r.stderr
    assert r.stderr.startswith("sweep: --cluster: cannot reach tcp://127.0.0.1:1") and \
        len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not out.exists()


def test_base_is_read_only_through_config_load(tmp_path, monkeypatch, capsys, fake_bin):
    """The sweep never opens --base itself (config.load does, with its checks): a path that
    only config.load (here a stand-in) can read is enough to get to the trials."""
    from tools.trial import config
    paper = config.load(PAPER)
    seen = []
    monkeypatch.setattr(sweep.trial_config, "load", lambda p: seen.append(Path(p)) or paper)
    with pytest.raises(AssertionError, match="starting trials"):
        main_refused(monkeypatch, capsys, "--base", str(tmp_path / "nowhere.toml"),
                     "--impulses", "4", "--out", str(tmp_path / "o"))
    assert seen == [tmp_path / "nowhere.toml"]


def test_plot_x_label_names_the_push_point(tmp_path, monkeypatch):
    import matplotlib.figure
    figs = []
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig",
                        lambda self, *a, **k: figs.append(self))

    res = [row(2, True, False), row(2, False, False), row(14, True, False),
           row(14, False, True)]
    for point, words in [("right_shoulder", "right shoulder"), ("both_shoulders",
                                                                 "both shoulders")]:
        sweep.plot(tmp_path / "s.png", res, sweep.summarize(res, [0.3]), 0.5, point)
        label = figs[-1].axes[-1].get_xlabel()
        assert label == f"push impulse J [N s] ({words}, 0.5 s, force J / 0.5 s)"


@pytest.mark.parametrize("kind", ["device", "fifo"])
def test_base_that_is_not_a_config_file_is_refused_at_once(tmp_path, kind):
    """`--base /dev/zero` read until memory ran out, a FIFO hung: config.load takes regular
    files of at most 1 MiB only."""
    import os
    import subprocess
    import sys
    base = tmp_path / "base.toml"
    if kind == "device":
        base.symlink_to("/dev/zero")
    else:
        os.mkfifo(base)
    r = subprocess.run([sys.executable, "-m", "tools.trial.sweep", "--base", str(base),
                        "--out", str(tmp_path / "sw")], cwd=ROOT, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and "not a regular file" in r.stderr, r.stderr
    assert not (tmp_path / "sw").exists()
