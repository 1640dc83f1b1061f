"""The vision pipeline on the twin's frames, and how far its tracks are from the ground truth."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from flyingbelt.twin.crowd import CrowdTracks
from flyingbelt.vision.detect import BackgroundSubtraction
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.pipeline import FrameRecord, track_frames
from flyingbelt.vision.policy import FollowPolicy


def detector_for(camera: FisheyeCamera) -> BackgroundSubtraction:
    """The background-subtraction detector, its smallest blob scaled with the image (60 px at
    640 × 480)."""
    return BackgroundSubtraction(min_area_px=max(15, int(60 * camera.width * camera.height
                                                         / (640 * 480))))


def observe(frames: Iterable[tuple[float, np.ndarray]], camera: FisheyeCamera,
            fps: float = 10.0, policy: FollowPolicy | None = None,
            on_frame=None) -> list[FrameRecord]:
    """Frames → detections → tracks → the policy's target, per frame (``vision.pipeline``)."""
    return track_frames(frames, camera, detector_for(camera), policy or FollowPolicy(), fps,
                        on_frame)


def floor_xy(angle_rad: float, distance_m: float, camera: FisheyeCamera) -> tuple[float, float]:
    """A track's (angle from home, floor distance) → floor (x, y) [m]."""
    a = angle_rad + camera.home_rad
    return distance_m * math.cos(a), distance_m * math.sin(a)


def track_errors(records: list[FrameRecord], tracks: CrowdTracks, camera: FisheyeCamera
                 ) -> np.ndarray:
    """For every vision track in every frame, the floor distance [m] to the nearest visitor
    present in the ground truth at that instant (inf if nobody is)."""
    out = []
    for r in records:
        truth = tracks.present(r.t)
        for _, angle, dist, _, _ in r.visitors:
            x, y = floor_xy(angle, dist, camera)
            out.append(min((math.hypot(x - tx, y - ty) for _, tx, ty in truth),
                           default=math.inf))
    return np.asarray(out)
