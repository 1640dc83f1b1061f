"""Vision: fisheye geometry, the tracker through crossings and occlusions, the policy, the
whole pipeline on a rendered scene with ground truth, the monitor and the 100 Hz stream."""

import math
from types import SimpleNamespace

import cv2
import numpy as np
import pytest

from flyingbelt.vision.detect import Detection, HogPeople, Yolo
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.pipeline import frames_from, targets_at_100hz, track_frames
from flyingbelt.vision.policy import FollowPolicy
from flyingbelt.vision.synthetic import SceneRenderer, Walker
from flyingbelt.vision.track import Tracker


def test_equidistant_projection_closed_form_and_round_trip():
    cam = FisheyeCamera(f_px=150, height_m=2.5, home_rad=0.3)
    u, v = cam.to_pixel(0.0, 2.5)  # 45° off the axis: r = f·π/4
    assert math.hypot(u - cam.cx, v - cam.cy) == pytest.approx(150 * math.pi / 4)
    rng = np.random.default_rng(0)
    for a, d in zip(rng.uniform(-3, 3, 50), rng.uniform(0, 6, 50), strict=True):
        a2, d2 = cam.to_floor(*cam.to_pixel(a, d))
        assert d2 == pytest.approx(d, abs=1e-9)
        assert math.remainder(a2 - a, 2 * math.pi) == pytest.approx(0, abs=1e-9)


def test_region_of_interest():
    cam = FisheyeCamera(roi_px=((100, 100), (300, 100), (300, 300), (100, 300)))
    assert cam.in_roi(200, 200) and not cam.in_roi(50, 200)
    with pytest.raises(ValueError, match="f_px"):
        FisheyeCamera(f_px=0)


def _walk(p0, p1, n):
    return [(p0[0] + (p1[0] - p0[0]) * k / (n - 1), p0[1] + (p1[1] - p0[1]) * k / (n - 1))
            for k in range(n)]


def test_tracker_keeps_ids_through_a_crossing_and_an_occlusion():
    n = 60
    a, b = _walk((50, 100), (350, 100), n), _walk((350, 110), (50, 110), n)
    tr = Tracker(0.1)
    ids_a, ids_b = set(), set()
    for k in range(n):
        (xa, ya), (xb, yb) = a[k], b[k]
        if abs(xa - xb) < 30:  # the blobs merge while they cross
            dets = [Detection((xa + xb) / 2, (ya + yb) / 2, 80, 40)]
        elif 40 <= k < 46:  # a passes behind something
            dets = [Detection(xb, yb, 20, 20)]
        else:
            dets = [Detection(xa, ya, 20, 20), Detection(xb, yb, 20, 20)]
        for t in tr.update(dets):
            if t.misses == 0 and abs(t.x[0] - xa) < 5 and abs(t.x[1] - ya) < 5:
                ids_a.add(t.tid)
            if t.misses == 0 and abs(t.x[0] - xb) < 5 and abs(t.x[1] - yb) < 5:
                ids_b.add(t.tid)
    assert len(ids_a) == 1 and len(ids_b) == 1 and ids_a != ids_b


def test_policy_nearest_threshold_and_idle():
    p = FollowPolicy(threshold_rad=math.radians(2), idle_delay_s=5, idle_angle_rad=0.5)
    assert p.update(0.0, [(1, 1.0, 3.0), (2, -1.0, 1.0)]) == -1.0  # the nearer one
    assert p.chosen == 2
    assert p.update(0.1, [(2, -1.0 + math.radians(1), 1.0)]) is None  # below the threshold
    assert p.update(0.2, [(2, -1.0 + math.radians(3), 1.0)]) == pytest.approx(
        -1.0 + math.radians(3))
    assert p.update(3.0, []) is None  # nobody, but not for long: hold
    assert p.update(5.3, []) == 0.5  # the idle angle after the delay
    assert p.update(6.0, []) is None  # sent once


@pytest.fixture(scope="module")
def scene_run():
    # visitors walk around the waist-high belt (≥ 0.6 m from its axis), two of them crossing
    walkers = [Walker(1, (-3.0, -1.6), (3.0, -0.4), 3.0, 23.0),
               Walker(2, (3.0, -1.6), (-3.0, -0.4), 4.0, 24.0),
               Walker(3, (0.8, 3.0), (0.8, -3.0), 11.0, 40.0, pause=(21.0, 34.0))]
    cam = FisheyeCamera()
    scene = SceneRenderer(cam, walkers, duration_s=30.0)
    return scene, track_frames(scene.frames(), cam, fps=scene.fps)


def test_pipeline_faces_the_nearest_visitor(scene_run):
    scene, recs = scene_run
    errs, dist = [], []
    for r in recs:
        truth = scene.truth(r.t)
        if r.t < 5 or not truth:  # the first visitor enters at 3 s; confirmation takes 3 frames
            continue
        _, x, y = min(truth, key=lambda p: math.hypot(p[1], p[2]))
        errs.append(abs(math.degrees(math.remainder(r.target - math.atan2(y, x), 2 * math.pi))))
        dist.append(math.hypot(x, y))
    errs, dist = np.array(errs), np.array(dist)
    # the policy resends only beyond a 2° change, so the held angle may lag by up to 2°
    assert np.mean(errs < 5) >= 0.95 and np.median(errs) < 2.0
    assert np.sqrt(np.mean(errs**2)) <= 3.0  # the issue's ≤ 3° rms


def test_ids_are_stable_for_each_person(scene_run):
    scene, recs = scene_run
    seen: dict[int, set[int]] = {}
    for r in recs:
        for tid, _, _, u, v in r.visitors:
            # the true person under the track, where that is unambiguous (not mid-crossing)
            d = sorted((math.dist(scene.cam.world_to_pixel(x, y), (u, v)), pid)
                       for pid, x, y in scene.truth(r.t))
            if d[0][0] < 10 and (len(d) == 1 or d[1][0] > 30):
                seen.setdefault(d[0][1], set()).add(tid)
    assert set(seen) == {1, 2, 3}
    assert all(len(ids) == 1 for ids in seen.values()), seen


def test_monitor_and_stream(scene_run, tmp_path):
    from flyingbelt.device import BeltClient
    from flyingbelt.device.virtual import VirtualBoard
    from flyingbelt.vision.monitor import VideoMonitor, annotate

    scene, recs = scene_run
    rec = next(r for r in recs if r.chosen is not None and r.t > 10)
    tid, _, _, u, v = next(vis for vis in rec.visitors if vis[0] == rec.chosen)
    track = SimpleNamespace(tid=tid, position=(u, v))
    raw = scene.render(rec.t)
    img = annotate(raw, scene.cam, rec, [track])
    # the chosen visitor's box is drawn in red 12 px around its track, the rest left alone
    b, g, r = img[round(v) - 12, round(u)]
    assert r > 200 and g < 60 and b < 60
    far = (slice(int(scene.cam.cy) + 100, int(scene.cam.cy) + 140), slice(0, 40))
    np.testing.assert_array_equal(img[far], raw[far])
    frames = [scene.render(k / 10) for k in range(5)]
    for path in (tmp_path / "m.avi", tmp_path / "pngs"):
        mon = VideoMonitor(path, scene.cam)
        for k in range(5):
            mon(frames[k], recs[k], [])
        mon.close()
    cap = cv2.VideoCapture(str(tmp_path / "m.avi"))
    back = []
    while (got := cap.read())[0]:
        back.append(got[1])
    cap.release()
    assert len(back) == 5 and back[0].shape == (scene.cam.height, scene.cam.width, 3)
    for k in range(5):  # MJPG is lossy: the same frames within a few grey levels
        expected = annotate(frames[k], scene.cam, recs[k], [])
        assert np.mean(np.abs(back[k].astype(float) - expected)) < 4.0
        png = cv2.imread(str(tmp_path / "pngs" / f"frame_{k:05d}.png"))
        np.testing.assert_array_equal(png, expected)
    targets = targets_at_100hz(recs)
    assert len(targets) == pytest.approx(100 * (recs[-1].t - recs[0].t), abs=2)
    with VirtualBoard(lockstep=True) as vb, BeltClient(vb.port) as belt:
        belt.home()
        belt.stream(np.degrees(targets), paced=False)
        st = belt.status()
    assert int(st["frames"]) == len(targets) and int(st["gaps"]) == 0


def test_detector_backends_and_bad_sources(tmp_path):
    hog = HogPeople()  # OpenCV 4.x is pinned for this
    # its boxes (x, y, w, h) and weights become centred detections with scores
    hog.hog = SimpleNamespace(detectMultiScale=lambda frame, winStride: (
        np.array([[10, 20, 30, 60], [100, 50, 40, 80]]), np.array([[0.7], [1.5]])))
    assert hog.detect(np.zeros((240, 320, 3), np.uint8)) == [
        Detection(25.0, 50.0, 30, 60, 0.7), Detection(120.0, 90.0, 40, 80, 1.5)]
    with pytest.raises(FileNotFoundError, match="weights not found"):
        Yolo(str(tmp_path / "yolo.pt"))
    with pytest.raises(FileNotFoundError, match="video not found"):
        next(frames_from(str(tmp_path / "none.mp4")))
    (tmp_path / "imgs").mkdir()
    with pytest.raises(ValueError, match="no images"):
        next(frames_from(str(tmp_path / "imgs")))
    from flyingbelt.vision.pipeline import VisionWarning

    good = np.zeros((48, 64, 3), np.uint8)
    with pytest.warns(VisionWarning, match="corrupt"):
        recs = track_frames([(0.0, good), (0.1, np.zeros(5)), (0.2, None),
                             (0.3, np.zeros((10, 10, 3), np.uint8)), (0.4, good)],
                            FisheyeCamera(width=64, height=48))
    assert len(recs) == 5 and recs[1].sent is None and recs[1].target == recs[0].target


def test_idle_return_happens_on_time():
    # one visitor leaves the view at 12 s; the belt goes to the idle angle 10 s later
    cam = FisheyeCamera()
    scene = SceneRenderer(cam, [Walker(1, (-2.0, 1.0), (6.0, 1.0), 3.0, 12.0)], duration_s=25.0)
    policy = FollowPolicy(idle_delay_s=5.0, idle_angle_rad=math.radians(30))
    recs = track_frames(scene.frames(), cam, policy=policy, fps=scene.fps)
    last_seen = max(r.t for r in recs if r.visitors)
    idle = [r.t for r in recs if r.sent is not None and r.chosen is None and r.t > 5]
    assert idle and idle[0] == pytest.approx(last_seen + 5.0, abs=0.15)
    assert recs[-1].target == pytest.approx(math.radians(30))


def test_cli_track_writes_the_log(tmp_path, capsys):
    from flyingbelt.cli import main

    log = tmp_path / "track.csv"
    assert main(["track", "--duration", "8", "--log", str(log), "--config",
                 "data/vision.toml", "--center", "320,240"]) == 0
    lines = log.read_text().splitlines()
    assert lines[0] == "t,angle_deg,visitor_id" and len(lines) == 81
    assert "virtual board" in capsys.readouterr().out
    assert main(["track", "--source", str(tmp_path / "missing.mp4")]) == 2
    assert "video not found" in capsys.readouterr().err
    bad = tmp_path / "v.toml"
    bad.write_text("[camera]\nfocal = 3\n")
    assert main(["track", "--config", str(bad)]) == 2
    assert "unknown key(s) ['focal']" in capsys.readouterr().err
