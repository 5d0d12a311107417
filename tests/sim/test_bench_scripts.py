"""Every script of `make bench` at its smallest size (ctest bench_smoke): that it runs to its
end and that the numbers it reports are finite. No timing or goal is asserted (a script's own
goal verdict, exit 1, is accepted; a crash or a traceback is not): `make bench` is an entry
point no other test runs, and it broke silently once (issue #20: a trial cut short that still
carried pushes wb-sim refuses).

The bench programs are measured without sanitizers, as `make bench` builds them: a Release tree
is configured and built under the test build (BENCH_BUILD) the first time.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(os.environ.get("WB_ROOT", Path(__file__).resolve().parents[2]))
FW_BUILD = Path(os.environ.get("WB_FW_BUILD", ROOT / "build" / "firmware"))
BENCH = Path(os.environ.get("BENCH_BUILD", ROOT / "build" / "bench-smoke"))
PY = sys.executable
TARGETS = ["bench_step_host_fixed", "bench_step_host_float", "planner-bench", "planner-bench3",
           "planner-solve", "sim-bench", "wb-sim", "armjoint-board"]


def finite_numbers(obj, where="") -> list[str]:
    """Paths of every number in obj that is not finite (NaN, inf)."""
    bad = []
    if isinstance(obj, dict):
        for k, v in obj.items():
            bad += finite_numbers(v, f"{where}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            bad += finite_numbers(v, f"{where}[{i}]")
    elif isinstance(obj, float) and not math.isfinite(obj):
        bad.append(where)
    return bad


def run(cmd, **kw) -> subprocess.CompletedProcess:
    r = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, cwd=ROOT,
                       stdin=subprocess.DEVNULL, **kw)
    assert "Traceback" not in r.stderr, r.stderr[-3000:]
    return r


@pytest.fixture(scope="module")
def bench_build() -> Path:
    run(["cmake", "-S", ROOT / "host_sim", "-B", BENCH, "-G", "Ninja",
         "-DCMAKE_BUILD_TYPE=Release", "-DWB_SANITIZE=OFF", f"-DWB_FW_BUILD={FW_BUILD}",
         f"-DWB_PYTHON={PY}"], check=True)
    run(["cmake", "--build", BENCH, "-j", "2", "--target", *TARGETS], check=True)
    return BENCH


def test_bench_core(bench_build, tmp_path):
    out = tmp_path / "core.json"
    r = run([PY, ROOT / "tools" / "bench_core.py", "--fw-build", FW_BUILD, "--host-build",
             bench_build, "--steps", "200", "--pil-seconds", "0.2", "--json", out], timeout=1200)
    assert r.returncode in (0, 1), r.stdout[-2000:] + r.stderr[-2000:]
    data = json.loads(out.read_text())
    assert data["rows"] and len(data["pil"]) == 2, data
    assert not finite_numbers(data), finite_numbers(data)


def test_bench_planner(bench_build, tmp_path):
    r = run([PY, ROOT / "tools" / "bench_planner.py", "--build", bench_build, "--n", "5",
             "--repeat", "1", "--scipy-starts", "1", "--out", tmp_path], timeout=600)
    assert r.returncode in (0, 1), r.stdout[-2000:] + r.stderr[-2000:]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert not finite_numbers(summary), finite_numbers(summary)


def test_bench_planner3(bench_build, tmp_path):
    r = run([PY, ROOT / "tools" / "bench_planner3.py", "--build", bench_build, "--n", "3",
             "--out", tmp_path], timeout=600)
    assert r.returncode in (0, 1), r.stdout[-2000:] + r.stderr[-2000:]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["problems"] == 3 and summary["compared"] >= 1, summary
    assert not finite_numbers(summary), finite_numbers(summary)
    rows = [json.loads(l) for l in (tmp_path / "bench3.jsonl").read_text().splitlines()]
    assert len(rows) == 3 and not finite_numbers(rows), rows


def test_sim_bench(bench_build):
    r = run([bench_build / "bin" / "sim-bench", "0.1", "40", "--rounds", "1"], timeout=300)
    assert r.returncode == 0, r.stderr
    lines = [json.loads(l) for l in r.stdout.splitlines() if l.startswith("{")]
    summary = lines[-1]
    assert "summary" in summary and len(lines) == 3, r.stdout
    for key in ("default_us_per_step", "old_us_per_step", "default_realtime_factor",
                "old_realtime_factor", "default_lcp_solves_per_step", "old_lcp_solves_per_step"):
        assert math.isfinite(summary[key]) and summary[key] > 0, (key, summary)
    assert not any(finite_numbers(l) for l in lines), r.stdout


def test_bench_sim_modes(bench_build):
    r = run([PY, ROOT / "tools" / "bench_sim_modes.py", "--bin", bench_build / "bin",
             "--duration", "0.2", "--repeat", "1"], timeout=900)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    figures = [float(l.split("x real time")[0].split()[-1])
               for l in r.stdout.splitlines() if "x real time" in l]
    assert len(figures) == 3 and all(math.isfinite(f) and f > 0 for f in figures), r.stdout
