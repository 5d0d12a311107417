"""Tests for tools/vcan/vcan-run, run against the real thing: whatever path it picks on this
machine (the QEMU guest on our hosts, whose kernel has no CAN; native SocketCAN elsewhere).

Every guest boot costs seconds under TCG, so the checks that need one share as few boots as
possible: one boot runs bus_check.sh (CAN round trips on both buses, working directory,
environment, files, output streams), one checks that an exit status is carried out. The rest
need no boot.

Run:  .venv/bin/python -m pytest tests/vcan
Set VCAN_RUN_MODE=guest (or native) to force a path.
"""

import os
import re
import shutil
import socket
import subprocess
import tempfile
import textwrap

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
VCAN_RUN = os.path.join(REPO, "tools", "vcan", "vcan-run")

# Generous: the first run in a fresh cache also downloads and unpacks the guest kernel.
RUN_TIMEOUT = 900

# A value that would break naive quoting on its way into the guest.
AWKWARD_VALUE = "two words, 'single' \"double\" $HOME `x` \\ and\na second line"

BUS_CHECK = textwrap.dedent(r"""
    # Runs under vcan-run. $1: where to put results (also the working directory);
    # $2: a directory outside /tmp.
    set -u
    out=$1
    other=$2

    pwd > "$out/pwd.txt"
    printf '%s' "$VCAN_TEST_VALUE" > "$out/env.txt"

    # roundtrip IFACE FRAME FILE: candump one frame on IFACE into FILE while sending FRAME.
    # Instead of guessing how long candump needs to start (seconds under TCG), send until
    # it has received something, then stop.
    roundtrip() {
        candump -n 1 "$1" > "$3" 2>&1 &
        pid=$!
        i=0
        while kill -0 "$pid" 2>/dev/null && [ "$i" -lt 100 ]; do
            sleep 0.2
            cansend "$1" "$2"
            i=$((i + 1))
        done
        kill "$pid" 2>/dev/null
        wait "$pid"
    }
    roundtrip vcan0 123#DEADBEEF "$out/vcan0.txt"
    roundtrip vcan1 456#C0FFEE "$out/vcan1.txt"

    cat /sys/class/net/vcan1/type > "$out/vcan1.type"
    ip -o link show vcan1 > "$out/vcan1.link"
    ip -o link show lo > "$out/lo.link"
    ip route show table all > "$out/routes.txt"

    echo "written in the guest" > "$other/outside-tmp.txt"
    echo "to-stdout"
    echo "to-stderr" >&2
""")


def vcan_run(args, cwd=None, env=None):
    return subprocess.run([VCAN_RUN, *args], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=RUN_TIMEOUT)


def explain(proc):
    return f"exit {proc.returncode}\n--- stdout:\n{proc.stdout}\n--- stderr:\n{proc.stderr}"


def read(path):
    with open(path) as f:
        return f.read()


def host_has_can():
    try:
        socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
        return True
    except (OSError, AttributeError):
        return False


@pytest.fixture(scope="module")
def bus_run(tmp_path_factory):
    """One vcan-run of bus_check.sh; yields (process, results dir, outside-/tmp dir)."""
    out = str(tmp_path_factory.mktemp("vcan-bus"))
    # /var/tmp is not under /tmp: in the guest it is on the cached 9p mount, whose writes must
    # still be on the host when vcan-run returns.
    other = tempfile.mkdtemp(prefix="vcan-run-test.", dir="/var/tmp")
    script = os.path.join(out, "bus_check.sh")
    with open(script, "w") as f:
        f.write(BUS_CHECK)
    env = dict(os.environ, VCAN_TEST_VALUE=AWKWARD_VALUE)
    try:
        proc = vcan_run(["--timeout", "300", "--", "sh", script, out, other], cwd=out, env=env)
        yield proc, out, other
    finally:
        shutil.rmtree(other, ignore_errors=True)


def test_bus_run_succeeds_and_says_which_path(bus_run):
    proc, _, _ = bus_run
    assert proc.returncode == 0, explain(proc)
    assert re.search(r"^vcan-run: using (native SocketCAN|QEMU guest)", proc.stderr, re.M), \
        explain(proc)


def test_cansend_candump_round_trip_on_vcan0(bus_run):
    proc, out, _ = bus_run
    frame = read(os.path.join(out, "vcan0.txt"))
    assert re.search(r"vcan0\s+123\s+\[4\]\s+DE AD BE EF", frame), f"{frame!r}\n{explain(proc)}"


def test_vcan1_exists_and_carries_frames(bus_run):
    proc, out, _ = bus_run
    assert read(os.path.join(out, "vcan1.type")).strip() == "280", explain(proc)  # ARPHRD_CAN
    link = read(os.path.join(out, "vcan1.link"))
    assert re.search(r"<[^>]*\bUP\b[^>]*>", link), link
    frame = read(os.path.join(out, "vcan1.txt"))
    assert re.search(r"vcan1\s+456\s+\[3\]\s+C0 FF EE", frame), f"{frame!r}\n{explain(proc)}"


def test_working_directory_environment_and_files_reach_the_host(bus_run):
    proc, out, other = bus_run
    assert read(os.path.join(out, "pwd.txt")).strip() == os.path.realpath(out), explain(proc)
    assert read(os.path.join(out, "env.txt")) == AWKWARD_VALUE
    assert read(os.path.join(other, "outside-tmp.txt")) == "written in the guest\n"


def test_command_output_reaches_the_caller(bus_run):
    proc, _, _ = bus_run
    assert proc.stdout.splitlines() == ["to-stdout"], explain(proc)
    assert "to-stderr" in proc.stderr.splitlines(), explain(proc)


def test_guest_loopback_has_multicast_for_lcm(bus_run):
    proc, out, _ = bus_run
    if "using QEMU guest" not in proc.stderr:
        pytest.skip("native path: the host's own lo configuration applies")
    assert "MULTICAST" in read(os.path.join(out, "lo.link"))
    assert re.search(r"^224\.0\.0\.0/4 dev lo", read(os.path.join(out, "routes.txt")), re.M)


def test_exit_status_is_carried_out(tmp_path):
    proc = vcan_run(["--timeout", "300", "--", "sh", "-c", "exit 7"], cwd=tmp_path)
    assert proc.returncode == 7, explain(proc)


def test_timeout_kills_the_run(tmp_path):
    # On the guest path this expires during the boot, on the native path during the sleep.
    proc = vcan_run(["--timeout", "3", "--", "sleep", "120"], cwd=tmp_path)
    assert proc.returncode == 124, explain(proc)
    assert "timed out after 3 s" in proc.stderr


def test_unknown_option_is_a_clear_usage_error():
    proc = vcan_run(["--no-such-option", "--", "true"])
    assert proc.returncode == 125, explain(proc)
    assert "unrecognized arguments: --no-such-option" in proc.stderr
    assert "usage: vcan-run" in proc.stderr


def test_missing_command_is_a_usage_error():
    proc = vcan_run(["--mode", "guest", "--"])
    assert proc.returncode == 125, explain(proc)
    assert "no COMMAND given" in proc.stderr


def test_bad_mode_is_a_usage_error():
    proc = vcan_run(["--mode", "kvm", "--", "true"])
    assert proc.returncode == 125, explain(proc)
    assert "invalid choice: 'kvm'" in proc.stderr


@pytest.mark.skipif(host_has_can(), reason="the host kernel has CAN")
def test_native_mode_without_can_fails_clearly():
    proc = vcan_run(["--mode", "native", "--", "true"])
    assert proc.returncode == 125, explain(proc)
    assert "--mode native: host kernel has no CAN" in proc.stderr


def test_help_documents_the_options():
    proc = vcan_run(["--help"])
    assert proc.returncode == 0
    for word in ("--mode", "--cache", "--timeout", "--smp", "--mem", "--env", "VCAN_GUEST_CACHE",
                 "exit status"):
        assert word in proc.stdout, word
