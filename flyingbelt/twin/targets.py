"""From the vision's frames to the belt's 100 Hz targets, and the ground truth's followed
visitor on the same ticks.

The firmware ticks every 10 ms (t_k = k·10 ms). A camera frame taken at t is decided
``delay_s`` later (the frame's transfer and processing); its target is held until the next
decision. Before the first decision the belt holds its idle angle. With several belts each
faces its own nearest visitor, chosen as the fleet's coordinator does (``belt_targets``).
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


class _Floor:
    """The belts as ``fleet.coordinator.BeltPolicies`` wants an installation."""

    def __init__(self, belts) -> None:
        self.belts = list(belts)


def belt_targets(records: list[FrameRecord], camera: FisheyeCamera, belts, t: np.ndarray,
                 delay_s: float = 0.1) -> dict[str, np.ndarray]:
    """Every belt's target at each tick [rad, wrapped], chosen as the coordinator does
    (``fleet.coordinator.BeltPolicies``: each belt faces its own nearest visitor) from the
    vision's tracks on the floor; ``belts`` are ``fleet.installation.Belt``."""
    from flyingbelt.fleet.coordinator import BeltPolicies
    from flyingbelt.fleet.fusion import Visitor

    policies = BeltPolicies(_Floor(belts))
    decided: dict[str, list[FrameRecord]] = {b.id: [] for b in belts}
    for r in records:
        seen = []
        for tid, angle, dist, _, _ in r.visitors:
            a = angle + camera.home_rad
            seen.append(Visitor(tid, dist * math.cos(a), dist * math.sin(a), r.t))
        for bid, target in policies.update(r.t, seen).items():
            decided[bid].append(FrameRecord(r.t, [], policies.policies[bid].chosen, None,
                                            target))
    return {b.id: held_targets(decided[b.id], t, delay_s, b.idle_rad) for b in belts}
