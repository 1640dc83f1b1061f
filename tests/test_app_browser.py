"""The installer's app in a real browser (headless Chromium, Playwright), as a person uses it:
connect to a virtual board, enter stopwatch trials, identify, design, upload and compare the
board's CRC shown in the page with the file's; change the region and the idle delay and find
them again after a restart; track the synthetic scene and compare the board's target with the
scene's ground truth; stop."""

from __future__ import annotations

import base64
import math
import re
import time
import tomllib

import numpy as np
import pytest

pytest.importorskip("playwright")
from flyingbelt.app import browser as fb_browser

if fb_browser.chromium_path() is None:
    pytest.skip("no Chromium (apt-get install chromium)", allow_module_level=True)

from playwright.sync_api import expect, sync_playwright

from flyingbelt.app import server
from flyingbelt.device import BeltClient
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.params import REPO_ROOT
from flyingbelt.shaping.coeffs import crc32_of_taps, from_xml
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.synthetic import SceneRenderer

# three trials per mode, 10 cycles each (the paper's belt: 2.44 s and 1.69 s periods)
TRIALS = [("swing", 10, 24.4), ("swing", 10, 24.6), ("swing", 10, 24.3),
          ("torsion", 10, 16.8), ("torsion", 10, 16.9), ("torsion", 10, 16.85)]
DECAY_LOG = REPO_ROOT / "data" / "logs" / "decay_paper.csv"
ROI = [(110, 50), (540, 40), (580, 250), (530, 440), (100, 430)]
T_MS = 120_000
MAX_LAG_S = 1.0  # the longest delay from a visitor's move to the board's target, tolerated


LIVE_IMAGE_SHOWN = """() => { const i = document.querySelector('.fb-live');
    return i !== null && i.complete && i.naturalWidth === 640; }"""


def shot(page, folder, name):
    path = folder / f"{name}.png"
    page.screenshot(path=str(path), full_page=True)
    assert "Traceback" not in page.inner_text("body"), f"a traceback on the page ({path})"
    return path


def fill(page, selector, value):
    box = page.locator(f"{selector} input")
    box.fill(str(value))
    box.press("Enter")


def nearest_truth_deg(scene, cam_roi, t):
    """The angle of the visitor the belt should face at scene time t (None: nobody)."""
    best = None
    for _, x, y in scene.truth(t):
        u, v = scene.cam.world_to_pixel(x, y)
        if cam_roi.in_roi(u, v) and math.hypot(x, y) <= 5.0:
            d = math.hypot(x, y)
            if best is None or d < best[0]:
                best = (d, math.degrees(math.atan2(y, x)))
    return None if best is None else best[1]


def saved_roi(settings):
    doc = tomllib.loads((settings / "vision.toml").read_text())
    return [tuple(p) for p in doc["camera"].get("roi", [])]


def wrap(a):
    return (a + 180.0) % 360.0 - 180.0


@pytest.fixture
def board(tmp_path):
    vb = VirtualBoard(flash=tmp_path / "board.flash").start()
    yield vb
    vb.stop()


def test_installer_end_to_end(tmp_path, board):
    settings, shots = tmp_path / "settings", tmp_path / "shots"
    shots.mkdir()
    with sync_playwright() as p:
        chromium = fb_browser.launch(p)
        proc, url = server.start(settings=settings, log=tmp_path / "voila1.log")
        try:
            page = fb_browser.open_app(chromium, url)
            # Connect to the board the test started (typed as its port), and home it
            fill(page, ".fb-port", board.port)
            page.click(".fb-connect")
            expect(page.locator(".fb-connect-msg")).to_contain_text("connected", timeout=T_MS)
            expect(page.locator(".fb-status-state")).to_be_visible(timeout=T_MS)
            fb_browser.tab(page, "Behaviour")
            page.click(".fb-home")
            # Calibrate: a dropped time-series log first (it gives the damping too) ...
            fb_browser.tab(page, "Calibrate")
            with page.expect_file_chooser() as chooser:
                page.click(".fb-log-upload")
            chooser.value.set_files(str(DECAY_LOG))
            expect(page.locator(".fb-modes")).to_contain_text("damping ξ", timeout=T_MS)
            # ... then three stopwatch trials per mode (and a mistyped one, removed), identify
            for mode, cycles, seconds in [*TRIALS, ("swing", 10, 99.0)]:
                fill(page, ".fb-new-mode", mode)
                fill(page, ".fb-new-cycles", cycles)
                fill(page, ".fb-new-seconds", seconds)
                page.click(".fb-add-trial")
            expect(page.locator(".fb-trial-row")).to_have_count(len(TRIALS) + 1, timeout=T_MS)
            page.locator(".fb-remove-trial").last.click()
            expect(page.locator(".fb-trial-row")).to_have_count(len(TRIALS), timeout=T_MS)
            page.click(".fb-identify")
            expect(page.locator(".fb-modes li").first).to_contain_text("swing", timeout=T_MS)
            omega = re.search(r"ω = ([\d.]+)", page.inner_text(".fb-modes li")).group(1)
            shot(page, shots, "calibrate")
            # Stabilise: the design for these modes; upload; the board's CRC equals the file's
            fb_browser.tab(page, "Stabilise")
            expect(page.locator(".fb-design")).to_contain_text(f"modes at {omega}", timeout=T_MS)
            expect(page.locator(".fb-upload")).to_be_enabled(timeout=T_MS)
            page.click(".fb-upload")
            expect(page.locator(".fb-board-crc")).to_be_visible(timeout=T_MS)
            href = page.locator(".fb-download").get_attribute("href")
            xml = base64.b64decode(href.split(",", 1)[1]).decode()
            file_crc = crc32_of_taps(from_xml(xml).taps)
            assert page.inner_text(".fb-board-crc") == f"{file_crc:08x}"
            assert page.inner_text(".fb-file-crc") == f"{file_crc:08x}"
            shot(page, shots, "stabilise")
            # Camera: the live view; a new region of interest by clicks on the image
            fb_browser.tab(page, "Camera")
            page.click(".fb-camera-run")
            page.wait_for_function(LIVE_IMAGE_SHOWN, timeout=T_MS)
            page.get_by_role("button", name="add region point").click()
            for u, v in ROI:
                page.locator(".fb-live").click(position={"x": u, "y": v})
                time.sleep(0.3)
            expect(page.locator(".fb-camera-msg")).to_contain_text(f"region: {len(ROI)} points",
                                                                   timeout=T_MS)
            assert saved_roi(settings) == [tuple(map(float, q)) for q in ROI]  # saved at once
            # Behaviour: the idle delay
            fb_browser.tab(page, "Behaviour")
            fill(page, ".fb-idle-delay-s", 25)
            expect(page.locator(".fb-idle-delay-s-msg")).to_contain_text("saved", timeout=T_MS)
            fill(page, ".fb-idle-delay-s", -4)  # a bad value: a message, nothing saved
            expect(page.locator(".fb-idle-delay-s-msg")).to_contain_text("between",
                                                                         timeout=T_MS)
            shot(page, shots, "behaviour")
            page.close()
        finally:
            server.stop(proc)
        saved = tomllib.loads((settings / "vision.toml").read_text())
        assert saved["policy"]["idle_delay_s"] == 25
        assert saved_roi(settings) == [tuple(map(float, q)) for q in ROI]

        # A restart of the app: the same values come back
        proc, url = server.start(settings=settings, log=tmp_path / "voila2.log")
        try:
            page = fb_browser.open_app(chromium, url)
            fb_browser.tab(page, "Behaviour")
            assert float(page.locator(".fb-idle-delay-s input").input_value()) == 25
            fb_browser.tab(page, "Connect")
            assert page.locator(".fb-port input").input_value() == board.port
            page.click(".fb-connect")
            expect(page.locator(".fb-status-state")).to_have_text("IDLE", timeout=T_MS)
            # Tracking on the synthetic scene: the board's target follows the visitor
            fb_browser.tab(page, "Behaviour")
            page.click(".fb-tracking")
            expect(page.locator(".fb-behaviour-msg")).to_contain_text("tracking on",
                                                                      timeout=T_MS)
            fb_browser.tab(page, "Monitor")
            scene = SceneRenderer(FisheyeCamera())
            roi_cam = FisheyeCamera(roi_px=tuple(ROI))
            errors, t_end = [], time.monotonic() + 40
            while len(errors) < 30 and time.monotonic() < t_end:
                time.sleep(0.5)
                text = page.inner_text(".fb-monitor-board")
                m = re.search(r"target (-?[\d.]+)° at scene time ([\d.]+) s", text)
                if not m:
                    continue
                # the target follows the visitor within a second (the tracker's lag grows
                # when a busy computer drops camera frames): the best match over that delay
                t_scene = float(m.group(2))
                truths = [nearest_truth_deg(scene, roi_cam, t_scene - lag)
                          for lag in np.arange(0.0, MAX_LAG_S + 1e-9, 0.1)]
                if None not in truths and t_scene > 6.0:  # the first person settled
                    errors.append(min(abs(wrap(float(m.group(1)) - t)) for t in truths))
            shot(page, shots, "monitor")
            fb_browser.tab(page, "Camera")
            page.wait_for_function(LIVE_IMAGE_SHOWN, timeout=T_MS)  # the view is back
            shot(page, shots, "camera")
            assert len(errors) >= 15, f"too few samples with a visitor: {errors}"
            close = sum(e < 10.0 for e in errors) / len(errors)
            assert close >= 0.8, f"board target within 10° of the visitor in {close:.0%}: " \
                                 f"{[round(e, 1) for e in errors]}"
            # Stop: the board reports STOPPED (in the page, and to a client of our own)
            page.click(".fb-stop")
            fb_browser.tab(page, "Connect")
            expect(page.locator(".fb-status-state")).to_have_text("STOPPED", timeout=T_MS)
            page.click(".fb-disconnect")
            expect(page.locator(".fb-connect-msg")).to_contain_text("disconnected",
                                                                    timeout=T_MS)
        finally:
            server.stop(proc)
        chromium.close()
    with BeltClient(board.port) as c:
        assert c.status()["state"] == "STOPPED"
    saved = tomllib.loads((settings / "vision.toml").read_text())  # the restarted app kept them
    assert saved["policy"]["idle_delay_s"] == 25
    assert saved_roi(settings) == [tuple(map(float, q)) for q in ROI]
