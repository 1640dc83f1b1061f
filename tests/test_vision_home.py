"""The belt's home direction through the vision chain: geometry, pipeline, monitor and the
``track`` CLI, with a nonzero home offset both ways.

The ground truth is the rendered scene's: a scene rendered by a camera whose home is 0 has its
floor x axis at image +x, so a visitor at floor (x, y) is at atan2(y, x) counter-clockwise in
the image, and the belt must be sent there minus its home direction. A scene rendered by a
camera with home h has its x axis at image angle h.
"""

import csv
import math

import cv2
import numpy as np
import pytest

from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.pipeline import track_frames
from flyingbelt.vision.synthetic import SceneRenderer, Walker

# an empty floor for 3 s (the background is learnt), then two visitors
WALKERS = [Walker(1, (-3.0, -1.6), (3.0, -0.4), 3.0, 10.0),
           Walker(2, (0.8, 3.0), (0.8, -3.0), 3.5, 12.0)]
DURATION_S = 10.0
HOMES_DEG = [50.0, -120.0]


def _wrap_deg(a_rad):
    return abs(math.degrees(math.remainder(a_rad, 2 * math.pi)))


def _errors(scene, times, targets, offset_rad):
    """|target − (true angle of the nearest visitor − offset)| [deg] once tracking is on."""
    errs = []
    for t, target in zip(times, targets, strict=True):
        truth = scene.truth(t)
        if t < 5.0 or not truth or target is None:
            continue
        _, x, y = min(truth, key=lambda p: math.hypot(p[1], p[2]))
        errs.append(_wrap_deg(target - (math.atan2(y, x) - offset_rad)))
    assert len(errs) >= 30
    return np.array(errs)


def _assert_faces(errs):
    assert np.median(errs) < 2.0 and np.mean(errs < 5.0) >= 0.95, np.round(errs, 1)


@pytest.fixture(scope="module")
def plain_scene():
    """A scene rendered by a camera with home 0, and its frames."""
    scene = SceneRenderer(FisheyeCamera(), WALKERS, duration_s=DURATION_S)
    return scene, list(scene.frames())


@pytest.mark.parametrize("home_deg", [17.0, -150.0])
def test_to_pixel_puts_home_at_its_image_angle(home_deg):
    h = math.radians(home_deg)
    cam = FisheyeCamera(home_rad=h)
    for a, d in ((0.0, 1.0), (math.radians(70), 2.0), (math.radians(-100), 0.7)):
        u, v = cam.to_pixel(a, d)
        r = 150.0 * math.atan2(d, 2.5)  # r = f·atan(d/H)
        # counter-clockwise as displayed: x right, y down
        assert u == pytest.approx(cam.cx + r * math.cos(a + h), abs=1e-9)
        assert v == pytest.approx(cam.cy - r * math.sin(a + h), abs=1e-9)
        a2, d2 = cam.to_floor(u, v)
        assert _wrap_deg(a2 - a) < 1e-9 and d2 == pytest.approx(d)
    # a pixel straight right of the centre is at −h from home
    a, _ = cam.to_floor(cam.cx + 50, cam.cy)
    assert _wrap_deg(a + h) < 1e-9


@pytest.mark.parametrize("home_deg", HOMES_DEG)
def test_pipeline_subtracts_the_home_direction(plain_scene, home_deg):
    scene, frames = plain_scene
    h = math.radians(home_deg)
    recs = track_frames(frames, FisheyeCamera(home_rad=h), fps=scene.fps)
    _assert_faces(_errors(scene, [r.t for r in recs], [r.target for r in recs], h))


def test_scene_of_a_turned_camera_is_turned_in_the_image():
    # rendered with home h, tracked by a camera that knows no home: the angles gain h
    h = math.radians(HOMES_DEG[0])
    scene = SceneRenderer(FisheyeCamera(home_rad=h), WALKERS, duration_s=DURATION_S)
    recs = track_frames(scene.frames(), FisheyeCamera(), fps=scene.fps)
    _assert_faces(_errors(scene, [r.t for r in recs], [r.target for r in recs], -h))


@pytest.mark.parametrize("home_deg", HOMES_DEG)
def test_rendered_visitor_appears_at_floor_angle_plus_home(home_deg):
    # one visitor at floor (1.5, 0.5) m: the blob is at image angle atan2(0.5, 1.5) + h
    h = math.radians(home_deg)
    cam = FisheyeCamera(home_rad=h)
    scene = SceneRenderer(cam, [Walker(1, (1.5, 0.5), (1.5, 0.5), 1.0, 2.0)])
    diff = np.abs(scene.render(1.5).astype(float) - scene.render(0.0)).sum(axis=2)
    r = 150.0 * math.atan2(math.hypot(1.5, 0.5), 2.5)

    def changed(angle):
        u, v = cam.cx + r * math.cos(angle), cam.cy - r * math.sin(angle)
        return diff[round(v) - 2:round(v) + 3, round(u) - 2:round(u) + 3].mean() > 60

    a = math.atan2(0.5, 1.5)
    assert changed(a + h) and not changed(a) and not changed(a - h)


def _logged(log):
    with open(log, newline="") as f:
        rows = list(csv.DictReader(f))
    return ([float(r["t"]) for r in rows],
            [math.radians(float(r["angle_deg"])) if r["angle_deg"] else None for r in rows])


@pytest.mark.parametrize("home_deg", HOMES_DEG)
def test_cli_track_logs_angles_from_home(plain_scene, tmp_path, home_deg, capsys):
    from flyingbelt.cli import main

    scene, frames = plain_scene
    folder = tmp_path / "frames"
    folder.mkdir()
    for k, (_, img) in enumerate(frames):
        cv2.imwrite(str(folder / f"f{k:04d}.png"), img)
    log = tmp_path / "track.csv"
    assert main(["track", "--source", str(folder), "--config", "data/vision.toml",
                 "--home-deg", str(home_deg), "--log", str(log)]) == 0
    assert "streamed" in capsys.readouterr().out
    times, angles = _logged(log)
    assert len(times) == len(frames)
    _assert_faces(_errors(scene, times, angles, math.radians(home_deg)))


def test_monitor_arrow_points_at_target_plus_home():
    from flyingbelt.vision.monitor import annotate
    from flyingbelt.vision.pipeline import FrameRecord

    h, target = math.radians(60), math.radians(-20)
    cam = FisheyeCamera(home_rad=h)
    img = annotate(np.full((480, 640, 3), 128, np.uint8), cam,
                   FrameRecord(1.0, [], None, target, target), [])

    def red_at(angle, r=40):
        u, v = cam.cx + r * math.cos(angle), cam.cy - r * math.sin(angle)
        b, g, rr = img[round(v), round(u)]
        return rr > 200 and g < 60 and b < 60

    assert red_at(target + h) and not red_at(target) and not red_at(target - h)
