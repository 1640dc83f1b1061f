"""A synthetic overhead scene with ground truth: people as textured ellipses with shadows,
walking along straight paths, crossing each other, one standing still for a long time, and a
slow lighting change. Rendered through the fisheye model; deterministic for a seed."""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from flyingbelt.vision.geometry import FisheyeCamera


@dataclass(frozen=True)
class Walker:
    """A visitor moving from ``start`` to ``stop`` (floor metres) between ``t0`` and ``t1``,
    present only then; ``pause`` = (t_a, t_b) stands still at the path's middle."""

    pid: int
    start: tuple[float, float]
    stop: tuple[float, float]
    t0: float
    t1: float
    pause: tuple[float, float] | None = None
    radius_m: float = 0.25

    def position(self, t: float) -> tuple[float, float] | None:
        if not self.t0 <= t <= self.t1:
            return None
        walk = self.t1 - self.t0
        if self.pause is not None:
            a, b = self.pause
            walk -= b - a
            s = (min(t, a) - self.t0 + max(0.0, t - b)) / walk
        else:
            s = (t - self.t0) / walk
        s = min(max(s, 0.0), 1.0)
        return (self.start[0] + s * (self.stop[0] - self.start[0]),
                self.start[1] + s * (self.stop[1] - self.start[1]))


def default_walkers() -> list[Walker]:
    """An empty floor for 3 s (the background is learnt), two people crossing, one who stops
    for 40 s, one arriving late. Nobody walks through the belt itself: it hangs at waist height,
    so paths keep at least 0.6 m from its axis."""
    return [
        Walker(1, (-3.0, -1.6), (3.0, -0.4), 3.0, 23.0),
        Walker(2, (3.0, -1.6), (-3.0, -0.4), 4.0, 24.0),         # crosses 1 at t ≈ 13 s
        Walker(3, (0.8, 3.0), (0.8, -3.0), 11.0, 73.0, pause=(21.0, 61.0)),  # stands still
        Walker(4, (-3.0, 3.5), (3.0, 0.5), 43.0, 68.0),
    ]


def present(walkers, t: float) -> list[tuple[int, float, float]]:
    """(id, x_m, y_m) of each walker present at t [s]."""
    return [(w.pid, *p) for w in walkers if (p := w.position(t)) is not None]


class SceneRenderer:
    def __init__(self, camera: FisheyeCamera | None = None, walkers=None, seed: int = 0,
                 fps: float = 10.0, duration_s: float = 75.0) -> None:
        camera = camera or FisheyeCamera()
        self.cam, self.fps, self.duration_s = camera, fps, duration_s
        self.walkers = default_walkers() if walkers is None else walkers
        rng = np.random.default_rng(seed)
        # a textured floor (smoothed noise) that the background model must learn
        noise = rng.normal(0, 1, (camera.height // 8 + 1, camera.width // 8 + 1))
        floor = cv2.resize(noise, (camera.width, camera.height), interpolation=cv2.INTER_CUBIC)
        self.floor = np.clip(120 + 18 * floor, 0, 255).astype(np.float32)
        self.rng = rng
        self.colors = {w.pid: rng.uniform(20, 235, 3) for w in self.walkers}

    def truth(self, t: float) -> list[tuple[int, float, float]]:
        """(id, x_m, y_m) of everyone in the scene at t."""
        return present(self.walkers, t)

    def render(self, t: float) -> np.ndarray:
        light = 1.0 + 0.25 * math.sin(2 * math.pi * t / 60.0)  # a slow lighting change
        img = np.repeat(self.floor[:, :, None], 3, axis=2) * light
        for pid, x, y in self.truth(t):
            w = next(w for w in self.walkers if w.pid == pid)
            u, v = self.cam.world_to_pixel(x, y)
            # apparent size from the fisheye's local scale at this distance
            d = math.hypot(x, y)
            scale = self.cam.f_px * self.cam.height_m / (self.cam.height_m**2 + d**2)
            a = max(4, int(w.radius_m * scale * 1.3))
            b = max(3, int(w.radius_m * scale * 0.8))
            ang = math.degrees(math.atan2(v - self.cam.cy, u - self.cam.cx))  # image axes
            shadow = img.copy()
            cv2.ellipse(shadow, (int(u + 0.6 * a), int(v + 0.6 * a)), (a, b), ang, 0, 360,
                        (0, 0, 0), -1)
            img = cv2.addWeighted(img, 0.6, shadow, 0.4, 0)
            color = tuple(float(c) * light for c in self.colors[pid])
            cv2.ellipse(img, (int(u), int(v)), (a, b), ang, 0, 360, color, -1)
            cv2.ellipse(img, (int(u), int(v)), (max(1, a // 2), max(1, b // 2)), ang, 0, 360,
                        tuple(0.7 * c for c in color), -1)  # a darker head: texture
        img += self.rng.normal(0, 3, img.shape)
        return np.clip(img, 0, 255).astype(np.uint8)

    def frames(self):
        """(t, frame) for the whole scene."""
        n = int(self.duration_s * self.fps)
        for k in range(n):
            t = k / self.fps
            yield t, self.render(t)
