"""The command-line conventions of the host programs (host_sim/trial/include/wb/trial/cli.hpp,
CLI11): --help on stdout with exit status 0; every usage error one line on stderr naming the
option, exit status 2, nothing created; numbers in the JSON grammar (no hex, inf or nan).
Nothing here runs a simulation or opens a bus: every case ends in argument parsing.
The binaries come from the build that registered this suite (PLANNER_BIN)."""
import os
import subprocess

import pytest

BIN = os.environ.get("PLANNER_BIN", os.path.join(os.path.dirname(os.path.dirname(
    os.path.dirname(os.path.abspath(__file__)))), "build", "host", "bin"))
PROGRAMS = ["planner-solve", "planner-bench", "planner-bench3", "wb-sim", "wb-planner", "sim-bench", "hil_master"]


def run(prog, args, **kw):
    exe = os.path.abspath(os.path.join(BIN, prog))
    if not os.access(exe, os.X_OK):
        pytest.skip(f"{exe} not built")
    return subprocess.run([exe] + args, capture_output=True, text=True, timeout=60,
                          stdin=subprocess.DEVNULL, **kw)


@pytest.mark.parametrize("prog", PROGRAMS)
def test_help(prog):
    r = run(prog, ["--help"])
    assert (r.returncode, r.stderr) == (0, "")
    assert r.stdout.startswith(f"usage: {prog}")
    assert "Exit status: 0 " in r.stdout and "2 usage" in r.stdout
    assert r.stdout.endswith("\n")


def _see(prog):
    return f" (see {prog} --help)\n"


USAGE_ERRORS = [
    # one number grammar: strtod's hex, inf and nan are not numbers
    ("wb-sim", ["--duration", "0x10"], "--duration: '0x10' is not a number"),
    ("wb-sim", ["--duration", "inf"], "--duration: 'inf' is not a number"),
    ("wb-sim", ["--kcd", "0x10,0,0,1"], "--kcd: '0x10' is not a number"),
    ("wb-sim", ["--kcd", "1,2,3"], "--kcd: expected k11,k12,k21,k22, got '1,2,3'"),
    ("wb-sim", ["--x-star", "1e999"], "--x-star: '1e999' is out of range"),
    ("wb-sim", ["--push", "1,0.2,abc"], "--push force: 'abc' is not a number"),
    ("wb-sim", ["--seed", "1.5"], "--seed: '1.5' is not an integer"),
    # an empty --method is an error, not the default
    ("wb-sim", ["--method="], "--method: empty value"),
    ("wb-sim", ["--method=", "paper"], "--method: empty value"),
    ("wb-sim", ["--method", ""], "--method: '' is not default or paper"),
    ("wb-sim", ["--method", "reference"], "--method: 'reference' is not default or paper"),
    # choices, ranges, unknown and repeated options
    ("wb-sim", ["--transport", "can"], "--transport: can not in {inproc,vcan,pil}"),
    ("wb-sim", ["--alpha-rate", "100"],
     "--alpha-rate: 100 is out of range; expected a number in [200, 1000]"),
    ("wb-sim", ["--alpha-min", "0"], "--alpha-min: 0 is out of range; expected a number in (0, 1]"),
    ("wb-sim", ["--duration", "1", "--duration", "2"],
     "--duration: At Most 1 required but received 2"),
    ("wb-sim", ["--bogus"], "The following argument was not expected: --bogus"),
    ("wb-sim", ["--duration", "--quiet"], "--duration: '--quiet' is not a number"),
    ("wb-sim", ["--planner", "external"],
     "--planner external needs --lcm-url (the planner process listens there)"),
    ("wb-planner", [], "--lcm-url is required"),
    ("wb-planner", ["--lcm-url", "memq://", "--method="], "--method: empty value"),
    ("wb-planner", ["--lcm-url", "memq://", "--idle-timeout", "0x3"],
     "--idle-timeout: '0x3' is not a number"),
    ("planner-bench", ["--repeat", "0"],
     "--repeat: 0 is out of range; expected a number in [1, 100000]"),
    ("planner-bench", ["--warmup", "0x1"], "--warmup: '0x1' is not a number"),
    ("planner-bench", ["--methods", "default,cobyla"],
     "--methods: unknown method 'cobyla' (default, paper, reference)"),
    ("planner-bench", ["--problems", "/nonexistent.jsonl"],
     "--problems: File does not exist: /nonexistent.jsonl"),
    ("sim-bench", ["0x5"], "seconds: '0x5' is not a number"),
    ("sim-bench", ["5", "40", "euler"], "stepper: euler not in {dantzig,quick,tree}"),
    ("sim-bench", ["5", "40", "quick", "reduced", "1.5"], "iterations: '1.5' is not an integer"),
    ("planner-solve", ["--rho", "0.3", "--kcd", "1,0,0,1", "--frobnicate", "1"],
     "The following arguments were not expected: 1 --frobnicate"),
]


@pytest.mark.parametrize("prog,args,message", USAGE_ERRORS)
def test_usage_error_names_the_option(tmp_path, prog, args, message):
    summary = tmp_path / "summary.json"
    extra = ["--summary", str(summary)] if prog in ("wb-sim", "wb-planner") else []
    r = run(prog, args + extra, cwd=tmp_path)
    assert (r.returncode, r.stdout) == (2, "")
    assert r.stderr == f"{prog}: {message}{_see(prog)}"
    assert list(tmp_path.iterdir()) == []  # nothing created


def test_negative_numbers_are_values_not_options():
    # "-1" after an option is its value (CLI11 recognises negative numbers); the range check
    # then names the option.
    r = run("wb-sim", ["--max-speed", "-1"])
    assert (r.returncode, r.stderr) == (2, "wb-sim: --max-speed must be >= 0" + _see("wb-sim"))


@pytest.mark.parametrize("args,message", [
    (["--bogus"], "unrecognized option '--bogus'"),
    (["--bus"], "option '--bus' requires an argument"),
    (["extra"], "unexpected argument 'extra'"),
])
def test_hil_master_usage_errors(args, message):
    r = run("hil_master", args)
    assert (r.returncode, r.stdout) == (2, "")
    assert message in r.stderr and "(see hil_master --help)" in r.stderr
