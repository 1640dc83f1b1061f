"""From the vision's frames to the belt's 100 Hz targets, and the ground truth's followed
visitor on the same ticks.

The firmware ticks every 10 ms (t_k = k·10 ms). A camera frame taken at t is decided
``delay_s`` later (the frame's transfer and processing); its target is held until the next
decision. Before the first decision the belt holds its idle angle.
"""

from __future__ import annotations

import math

import numpy as np

from flyingbelt.twin.crowd import CrowdTracks
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.pipeline import FrameRecord

TICK_S = 0.01


def ticks(duration_s: float) -> np.ndarray:
    return np.arange(round(duration_s / TICK_S)) * TICK_S


def held_targets(records: list[FrameRecord], t: np.ndarray, delay_s: float = 0.1,
                 idle_rad: float = 0.0) -> np.ndarray:
    """The target at each tick [rad, wrapped as the vision reports it]."""
    times = np.array([r.t + delay_s for r in records])
    held, cur = [], idle_rad
    for r in records:
        cur = r.target if r.target is not None else cur
        held.append(cur)
    held = np.asarray([idle_rad, *held])
    idx = np.searchsorted(times, t + 1e-9, side="right")  # 0: before the first decision
    return held[idx]


def followed_truth(tracks: CrowdTracks, t: np.ndarray, camera: FisheyeCamera,
                   belt_xy: tuple[float, float] = (0.0, 0.0)
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per tick, from the ground truth: the bearing of the visitor nearest the belt among those
    the camera sees [rad, from home, wrapped], their id (−1 if nobody) and their distance [m]
    (NaN if nobody)."""
    bearing = np.full(t.size, np.nan)
    who = np.full(t.size, -1, dtype=int)
    dist = np.full(t.size, np.nan)
    bx, by = belt_xy
    for k, tk in enumerate(t):
        best = None
        for pid, x, y in tracks.present(float(tk)):
            if not camera.in_roi(*camera.world_to_pixel(x, y)):
                continue
            d = math.hypot(x - bx, y - by)
            if best is None or d < best[0]:
                best = (d, pid, math.atan2(y - by, x - bx) - camera.home_rad)
        if best is not None:
            dist[k], who[k] = best[0], best[1]
            bearing[k] = math.atan2(math.sin(best[2]), math.cos(best[2]))
    return bearing, who, dist
