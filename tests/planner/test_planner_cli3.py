"""planner-solve's 3-D problems (host_sim/planner/include/wb/planner/problem3_io.hpp): the
--problem3 option, 3-D lines in --batch next to 2-D ones, the planar flag against the 2-D
answer, and the errors naming the field. Binaries from PLANNER_BIN (the registering build)."""
import json
import math
import os
import subprocess

import pytest

ROOT = os.environ.get("WB_ROOT", os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))
BIN = os.environ.get("PLANNER_BIN", os.path.join(ROOT, "build", "host", "bin"))
SOLVE = os.path.join(BIN, "planner-solve")
WALL = {"normal": [1, 0, 0], "rho": 0.30, "kcd": [2000, 5000, 10000]}

pytestmark = pytest.mark.skipif(not os.access(SOLVE, os.X_OK), reason=f"{SOLVE} not built")


def run(args, stdin=None):
    return subprocess.run([SOLVE] + args, input=stdin, capture_output=True, text=True,
                          timeout=300)


def test_problem3_option_puts_the_hand_on_the_plane():
    r = run(["--problem3", json.dumps(WALL)])
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["status"] == "ok" and out["feasible"]
    assert len(out["q"]) == 3 and len(out["k_qi"]) == 3 and len(out["k_c"]) == 9
    assert abs(out["hand"][0] - 0.30) < 1e-6 and abs(out["residuals"]["wall"]) < 1e-6
    assert out["residuals"]["elbow"] < 0 and out["side"] == "right"


def test_planar_problem3_is_the_2d_answer():
    planar = dict(WALL, qlim=[-3.1458, 1.9157, 0, 0, -0.1512, 2.2050], planar=True)
    lines = json.dumps(planar) + "\n" + json.dumps({"rho": 0.30, "kcd": [2000, 0, 0, 10000],
                                                    "l1": math.hypot(0.015, 0.18),
                                                    "l2": math.hypot(0.015, 0.22),
                                                    "qlim": [-3.1458, 1.9157, -0.1512, 2.2050]})
    r = run(["--batch"], stdin=lines + "\n")
    assert r.returncode == 0, r.stderr
    three, two = (json.loads(l) for l in r.stdout.splitlines())
    assert (three["line"], two["line"]) == (1, 2)
    assert abs(three["cost"] - two["cost"]) < 1e-11
    assert abs(three["q"][0] - two["q"][0]) < 1e-6 and abs(three["q"][2] - two["q"][1]) < 1e-6
    assert three["q"][1] == 0


@pytest.mark.parametrize("fields, message", [
    (dict(WALL, normal=[1, 1, 0]), "normal: wall normal must be a finite unit vector"),
    (dict(WALL, kcd=[1, 2]), "kcd: expected 3 or 9 number(s), got 2"),
    (dict(WALL, kqf=[120, 120]), "kqf: expected 1 or 3 numbers, got 2"),
    (dict(WALL, side="middle"), 'side: unknown "middle" (right, left)'),
    (dict(WALL, method="paper"), 'method: unknown "paper" for a 3-D problem'),
    (dict(WALL, planar=True), "planar: needs the shoulder roll pinned at 0"),
    (dict(WALL, planar=1), "planar: expected true or false"),
    (dict(WALL, mu=0.1), "mu: unknown field (3-D problem)"),
    ({"normal": [1, 0, 0], "kcd": [1, 1, 1]}, "rho: required"),
])
def test_bad_3d_fields_are_named(fields, message):
    r = run(["--problem3", json.dumps(fields)])
    assert r.returncode == 1 and r.stdout == ""
    assert r.stderr.startswith("planner-solve: " + message), r.stderr
    b = run(["--batch"], stdin=json.dumps(fields) + "\n")
    assert b.returncode == 1
    line = json.loads(b.stdout)
    assert line["status"] == "invalid_problem" and line["error"].startswith(message)


def test_problem3_usage_errors():
    r = run(["--problem3", json.dumps(WALL), "--batch"])
    assert r.returncode == 2 and "--problem3 and --batch exclude each other" in r.stderr
    r = run(["--problem3", json.dumps(WALL), "--rho", "0.3"])
    assert r.returncode == 2 and "--problem3 takes no 2-D problem options" in r.stderr
    r = run(["--problem3", "{}"])
    assert r.returncode == 1 and "normal: required" in r.stderr
