"""Frames → detections → tracks → the belt's target, frame by frame, and the 100 Hz stream."""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from flyingbelt.vision.detect import BackgroundSubtraction
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.policy import FollowPolicy
from flyingbelt.vision.track import Tracker


class VisionWarning(UserWarning):
    """A frame was skipped or a source misbehaved; the belt keeps its last target."""


@dataclass(frozen=True)
class FrameRecord:
    t: float
    visitors: list[tuple[int, float, float, float, float]]  # id, angle, distance, u, v
    chosen: int | None
    sent: float | None  # the angle sent this frame [rad], if any
    target: float | None  # the angle the belt is going to [rad]


def frames_from(source: str | int, fps: float = 10.0) -> Iterator[tuple[float, np.ndarray]]:
    """(t, frame) from a camera index, a video file or a folder of images."""
    if isinstance(source, int) or (isinstance(source, str) and source.isdigit()):
        cap = cv2.VideoCapture(int(source))
    elif Path(source).is_dir():
        files = sorted(p for p in Path(source).iterdir()
                       if p.suffix.lower() in (".png", ".jpg", ".jpeg", ".bmp"))
        if not files:
            raise ValueError(f"no images in {source}")
        for k, f in enumerate(files):
            img = cv2.imread(str(f))
            if img is None:
                raise ValueError(f"cannot read image {f}")
            yield k / fps, img
        return
    else:
        if not Path(source).exists():
            raise FileNotFoundError(f"video not found: {source}")
        cap = cv2.VideoCapture(str(source))
    if not cap.isOpened():
        raise ValueError(f"cannot open video source {source!r}")
    rate = cap.get(cv2.CAP_PROP_FPS) or fps
    k = 0
    while True:
        ok, img = cap.read()
        if not ok:
            break
        yield k / rate, img
        k += 1
    cap.release()


def track_frames(frames: Iterable[tuple[float, np.ndarray]], camera: FisheyeCamera,
                 detector=None, policy: FollowPolicy | None = None, fps: float = 10.0,
                 on_frame=None) -> list[FrameRecord]:
    detector = detector or BackgroundSubtraction()
    tracker = Tracker(1.0 / fps)
    policy = policy or FollowPolicy()
    out: list[FrameRecord] = []
    target = None
    shape = None
    for t, frame in frames:
        ok = isinstance(frame, np.ndarray) and frame.ndim in (2, 3) and frame.size > 0
        if ok and shape is not None and frame.shape != shape:
            ok = False
        if not ok:
            warnings.warn(VisionWarning(f"frame at t = {t:.2f} s is corrupt "
                                        f"({getattr(frame, 'shape', type(frame).__name__)}); "
                                        "skipped, the belt keeps its target"), stacklevel=2)
            out.append(FrameRecord(t, [], policy.chosen, None, target))
            continue
        shape = frame.shape
        tracks = tracker.update(detector.detect(frame))
        visitors = []
        for tr in tracks:
            u, v = tr.position
            if camera.in_roi(u, v):
                angle, dist = camera.to_floor(u, v)
                visitors.append((tr.tid, angle, dist, u, v))
        sent = policy.update(t, [(i, a, d) for i, a, d, _, _ in visitors])
        target = sent if sent is not None else target
        rec = FrameRecord(t, visitors, policy.chosen, sent, target)
        out.append(rec)
        if on_frame is not None:
            on_frame(frame, rec, tracks)
    return out


def targets_at_100hz(records: list[FrameRecord], start_rad: float = 0.0) -> np.ndarray:
    """The belt's target every 10 ms [rad]: each camera frame's target held until the next."""
    if len(records) < 2:
        return np.array([start_rad])
    t = np.arange(records[0].t, records[-1].t, 0.01)
    times = np.array([r.t for r in records])
    held, cur = [], start_rad
    for r in records:
        cur = r.target if r.target is not None else cur
        held.append(cur)
    idx = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(records) - 1)
    return np.unwrap(np.asarray(held)[idx])
