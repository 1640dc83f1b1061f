"""Frames of the crowd with ground truth: ``vision.synthetic.SceneRenderer`` fed with the
visitors JuPedSim moved, seen by the overhead fisheye over the belt."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from flyingbelt.twin.crowd import CrowdTracks, Room, walkers
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.synthetic import SceneRenderer

#: The default camera: 320 × 240 px (cheap to render and to track), the 180° lens spanning
#: the image's height.
DEFAULT_CAMERA = FisheyeCamera(width=320, height=240, f_px=75.0, height_m=2.5)
#: Clothes seen from above [BGR]: saturated, or far darker or brighter than the grey floor.
CLOTHES = ((40, 40, 200), (200, 70, 30), (40, 170, 40), (30, 200, 230), (190, 40, 190),
           (235, 235, 235), (25, 25, 25), (0, 120, 240))
SHOULDER_M = 0.3  # half the shoulders' width, what the camera sees from above


def camera_for(room: Room, camera: FisheyeCamera) -> FisheyeCamera:
    """``camera`` with the room's walls as its region (what an installer draws): tracks that
    coast out through a wall are dropped."""
    hx, hy = room.half_x, room.half_y
    s = np.linspace(-1.0, 1.0, 9)
    edge = [(hx * v, -hy) for v in s] + [(hx, hy * v) for v in s] + \
        [(-hx * v, hy) for v in s] + [(-hx, -hy * v) for v in s]
    return replace(camera, roi_px=tuple(camera.world_to_pixel(x, y) for x, y in edge))


def renderer(tracks: CrowdTracks, duration_s: float, fps: float = 10.0,
             camera: FisheyeCamera = DEFAULT_CAMERA, seed: int = 0) -> SceneRenderer:
    """The scene's renderer; ``truth(t)`` gives (id, x, y) of everyone present. Visitors are
    drawn with their shoulders' width and in clothes from ``CLOTHES`` (seeded)."""
    people = walkers(tracks)
    for w in people:
        w.radius_m = max(w.radius_m, SHOULDER_M)
    r = SceneRenderer(camera, people, seed, fps, duration_s)
    order = np.random.default_rng(seed).permutation(len(CLOTHES))
    r.colors = {w.pid: np.array(CLOTHES[order[k % len(CLOTHES)]], float)
                for k, w in enumerate(people)}
    return r


def frames(tracks: CrowdTracks, duration_s: float, fps: float = 10.0,
           camera: FisheyeCamera = DEFAULT_CAMERA, seed: int = 0
           ) -> Iterator[tuple[float, np.ndarray]]:
    """(t, frame) every 1/fps s; the same frames for the same seed."""
    return renderer(tracks, duration_s, fps, camera, seed).frames()
