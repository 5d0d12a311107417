"""The trial in a real browser: `make view`'s web path (tools/trial/view.py --web: Rerun's web
viewer serving trial.rrd on 127.0.0.1) opened in Debian's headless Chromium (software rendering:
--use-angle=swiftshader --enable-unsafe-swiftshader), driven by selenium and chromium-driver. A
screenshot must show the robot: pixels of its trunk's orange, its arms' blue and its feet's green
(tools/trial/urdf_scene.py COLORS) inside the 3-D view, where the robot stands, not a blank or
grey canvas. The viewer's telemetry and example fetches fail offline, harmlessly.

Chromium and chromium-driver come with `tools/setup.sh --tests` (make test): a missing binary is
a failure (a broken set-up); a browser that is there but cannot start on this machine is a skip
that says why."""
from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from trial_helpers import ROOT

sys.path.insert(0, str(ROOT))
from tools.trial import urdf_scene  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
DRIVER = "/usr/bin/chromedriver"
WIDTH, HEIGHT = 1280, 800  # what the software rasterizer draws each frame
# The web viewer's wasm compiles and renders under the software rasterizer on 2 shared cores:
# measured 20-60 s on a quiet machine, over 150 s at a load of 10 (a screenshot command then
# blocks until the renderer answers, up to selenium's 120 s), so the limit is generous.
LOAD_LIMIT_S = 480


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def served(viewer_trial):
    """view.py --web on free ports: yields the URL it prints; stopped (its process group) after."""
    web, grpc = free_port(), free_port()
    p = subprocess.Popen([sys.executable, "-m", "tools.trial.view", str(viewer_trial), "--web",
                          "--web-port", str(web), "--grpc-port", str(grpc)], cwd=ROOT,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        url = p.stdout.readline().strip()
        assert url.startswith(f"http://127.0.0.1:{web}/?url="), (url, p.stderr.read()
                                                                 if p.poll() is not None else "")
        yield url
    finally:
        os.killpg(p.pid, signal.SIGTERM)
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    for port in (web, grpc):  # nothing left serving
        with socket.socket() as s:
            assert s.connect_ex(("127.0.0.1", port)) != 0, port


def browser():
    for exe in (CHROMIUM, DRIVER):
        assert shutil.which(exe), f"{exe} is missing: tools/setup.sh --tests installs it"
    from selenium import webdriver
    from selenium.common.exceptions import WebDriverException
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    # do not wait for every resource: the viewer's own fetches (telemetry, examples) fail
    # offline, and the page is the wasm application that keeps loading the recording
    opts.page_load_strategy = "eager"
    for a in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage",
              "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
              f"--window-size={WIDTH},{HEIGHT}", "--no-first-run", "--disable-extensions"):
        opts.add_argument(a)
    try:
        return webdriver.Chrome(service=Service(DRIVER), options=opts)
    except WebDriverException as e:
        pytest.skip(f"Chromium cannot start on this machine: {str(e).splitlines()[0]}")


def robot_pixels(png: Path) -> dict[str, int]:
    """Pixels of each robot colour's hue inside the 3-D view's canvas (the blueprint puts it in
    the left 3/5 of the viewer, above the text log; the viewer's own buttons, blue when
    selected, are outside this box). By hue and saturation, not by exact colour: the viewer
    shades the shapes, and the translucent wall greys what is behind it."""
    from matplotlib.colors import rgb_to_hsv
    from PIL import Image

    img = np.asarray(Image.open(png).convert("RGB")).astype(float) / 255.0
    h, w, _ = img.shape
    hsv = rgb_to_hsv(img[int(0.10 * h):int(0.62 * h), int(0.01 * w):int(0.57 * w)])
    coloured = (hsv[..., 1] > 0.4) & (hsv[..., 2] > 0.25)  # the floor, wall, grid are grey
    out = {}
    for part in ("trunk", "arm", "foot"):
        ref = rgb_to_hsv(np.array([urdf_scene.COLORS[part][:3]]))[0, 0]
        d = np.abs(hsv[..., 0] - ref)
        out[part] = int((coloured & (np.minimum(d, 1 - d) < 0.05)).sum())  # within 18 degrees
    return out


# Of the 3-D view's canvas (about 700 x 400 pixels at this window size), the robot as the
# blueprint's eye sees it at the trial's end covers thousands of trunk pixels and hundreds of arm
# and foot pixels (measured 4302, 638, 569 at 1600 x 900); the loading screen or an empty scene
# has none of these hues.
MIN_PIXELS = {"trunk": 1000, "arm": 150, "foot": 150}


def drawn(seen: dict[str, int]) -> bool:
    return all(seen.get(k, 0) >= n for k, n in MIN_PIXELS.items())


def test_the_web_viewer_draws_the_robot(served, tmp_path):
    from selenium.common.exceptions import TimeoutException

    drv = browser()
    shot = tmp_path / "viewer.png"
    try:
        drv.set_page_load_timeout(LOAD_LIMIT_S)
        drv.get(served)
        deadline = time.monotonic() + LOAD_LIMIT_S
        seen = {}
        while time.monotonic() < deadline:
            time.sleep(5)
            try:
                drv.save_screenshot(str(shot))
            except TimeoutException:  # the renderer busy with the wasm under swiftshader
                continue
            seen = robot_pixels(shot)
            if drawn(seen):
                break
    finally:
        drv.quit()
    keep = ROOT / "build" / "test-artifacts"
    keep.mkdir(parents=True, exist_ok=True)
    shutil.copy(shot, keep / "rerun-web-viewer.png")  # to look at after a failure
    print(f"robot pixels in the 3-D view: {seen}; screenshot {keep / 'rerun-web-viewer.png'}")
    assert drawn(seen), seen
