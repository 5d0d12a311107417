"""Test set-up of the trial analysis: the repository on sys.path (the CLI is `python -m
tools.trial.analyze`) and the generated Python LCM types.

The types come from WB_LCMTYPES_PYTHON (set by the build's test driver) or build/host; when
neither exists (a checkout without a host build) they are generated here with lcm-gen, so the
analysis tests do not depend on the C++ build having run.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))


def _have_types(d: Path) -> bool:
    return (d / "wallbrace" / "__init__.py").is_file()


@pytest.fixture(scope="session", autouse=True)
def lcm_types(tmp_path_factory):
    env = os.environ.get("WB_LCMTYPES_PYTHON")
    if env and _have_types(Path(env)):
        return Path(env)
    for d in ([Path(os.environ["WB_HOST_BUILD"]) / "lcmtypes" / "python"]
              if os.environ.get("WB_HOST_BUILD") else []) + \
            [ROOT / "build" / "host" / "lcmtypes" / "python"]:
        if _have_types(d):
            os.environ["WB_LCMTYPES_PYTHON"] = str(d)
            return d
    gen = shutil.which("lcm-gen")
    if not gen:
        pytest.skip("no generated Python LCM types and no lcm-gen to make them")
    d = tmp_path_factory.mktemp("lcmtypes")
    subprocess.run([gen, "-p", "--ppath", str(d)] + sorted(str(p) for p in
                   (ROOT / "lcmtypes").glob("*.lcm")), check=True)
    os.environ["WB_LCMTYPES_PYTHON"] = str(d)
    return d


def pytest_configure(config):
    config.addinivalue_line("markers", "vcan: runs over SocketCAN vcan (the QEMU guest here)")


@pytest.fixture(scope="session")
def viewer_trial(tmp_path_factory, lcm_types):
    """The paper trial (tools/scenarios/paper.toml, 4 s), in-process, as `make hil` runs it but
    without the GIF: its folder holds trial.lcmlog, trial.mcap and trial.rrd. Shared by the
    viewer tests (test_export_mcap.py, test_rerun.py, test_browser.py: one ctest entry, so it
    runs once)."""
    from trial_helpers import BIN, PAPER, run

    if not (BIN / "wb-sim").exists():
        pytest.skip(f"no {BIN}/wb-sim: build the host side first (make)")
    out = tmp_path_factory.mktemp("viewers") / "paper"
    r = run([str(PAPER), "--out", str(out), "--transport", "inproc", "--no-gif"], timeout=1500)
    assert r.returncode == 0, r.stderr[-3000:]
    for f in ("trial.lcmlog", "trial.mcap", "trial.rrd", "report.md"):
        assert (out / f).stat().st_size > 0, f
    return out
