"""A ByteTrack-style multi-object tracker: a constant-velocity Kalman filter per person,
Hungarian assignment (``scipy.optimize.linear_sum_assignment``) of confident detections first,
then of weak ones, and tracks that coast on their prediction through short occlusions.
Written here (about a hundred lines) rather than taken from ``trackers``: we track centroids
in the fisheye image, with gating in pixels, and need the coasting behaviour to be testable."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

from flyingbelt.vision.detect import Detection


@dataclass
class Track:
    tid: int
    x: np.ndarray  # [u, v, du/dt, dv/dt] [px, px/s]
    P: np.ndarray
    hits: int = 1
    misses: int = 0
    confirmed: bool = False
    history: list = field(default_factory=list)

    @property
    def position(self) -> tuple[float, float]:
        return float(self.x[0]), float(self.x[1])


class Tracker:
    def __init__(self, dt_s: float, gate_px: float = 45.0, max_misses: int = 30,
                 n_init: int = 3, high_score: float = 0.5, accel_px_s2: float = 150.0,
                 meas_px: float = 3.0) -> None:
        self.dt, self.gate, self.max_misses, self.n_init = dt_s, gate_px, max_misses, n_init
        self.high = high_score
        dt = dt_s
        self.F = np.array([[1, 0, dt, 0], [0, 1, 0, dt], [0, 0, 1, 0], [0, 0, 0, 1]], float)
        g = np.array([[dt**2 / 2, 0], [0, dt**2 / 2], [dt, 0], [0, dt]])
        self.Q = g @ g.T * accel_px_s2**2  # white-acceleration process noise
        self.H = np.eye(2, 4)
        self.R = np.eye(2) * meas_px**2
        self.tracks: list[Track] = []
        self.next_id = 1

    def _predict(self) -> None:
        for t in self.tracks:
            t.x = self.F @ t.x  # x ← F x
            t.P = self.F @ t.P @ self.F.T + self.Q  # P ← F P Fᵀ + Q

    def _correct(self, t: Track, d: Detection) -> None:
        z = np.array([d.x, d.y])
        S = self.H @ t.P @ self.H.T + self.R
        K = t.P @ self.H.T @ np.linalg.inv(S)  # K = P Hᵀ S⁻¹
        t.x = t.x + K @ (z - self.H @ t.x)
        t.P = (np.eye(4) - K @ self.H) @ t.P
        t.hits += 1
        t.misses = 0
        t.confirmed = t.confirmed or t.hits >= self.n_init

    def _assign(self, tracks: list[Track], dets: list[Detection]):
        if not tracks or not dets:
            return [], list(range(len(tracks))), list(range(len(dets)))
        cost = np.array([[np.hypot(t.x[0] - d.x, t.x[1] - d.y) for d in dets] for t in tracks])
        rows, cols = linear_sum_assignment(cost)
        pairs = [(r, c) for r, c in zip(rows, cols, strict=True) if cost[r, c] <= self.gate]
        used_t = {r for r, _ in pairs}
        used_d = {c for _, c in pairs}
        return (pairs, [i for i in range(len(tracks)) if i not in used_t],
                [j for j in range(len(dets)) if j not in used_d])

    def _merged(self, detections: list[Detection]) -> tuple[list[Detection], set[int]]:
        """A blob that covers the predictions of two or more confirmed tracks is people
        crossing: it updates none of them (a merged centroid would corrupt both velocities);
        they coast on their predictions, without counting misses, until they separate."""
        keep, occluded = [], set()
        for d in detections:
            inside = [t.tid for t in self.tracks if t.confirmed
                      and abs(t.x[0] - d.x) <= 0.6 * d.w and abs(t.x[1] - d.y) <= 0.6 * d.h]
            if len(inside) >= 2:
                occluded.update(inside)
            else:
                keep.append(d)
        return keep, occluded

    def update(self, detections: list[Detection]) -> list[Track]:
        """One frame; returns the confirmed tracks that are visible or coasting."""
        self._predict()
        detections, occluded = self._merged(detections)
        free = [t for t in self.tracks if t.tid not in occluded]
        high = [d for d in detections if d.score >= self.high]
        low = [d for d in detections if d.score < self.high]
        pairs, left_t, left_d = self._assign(free, high)
        for r, c in pairs:
            self._correct(free[r], high[c])
        rest = [free[i] for i in left_t]
        pairs2, left_t2, _ = self._assign(rest, low)
        for r, c in pairs2:
            self._correct(rest[r], low[c])
        for i in left_t2:
            rest[i].misses += 1
        for j in left_d:
            d = high[j]
            self.tracks.append(Track(self.next_id, np.array([d.x, d.y, 0.0, 0.0]),
                                     np.diag([9.0, 9.0, 400.0, 400.0])))
            self.next_id += 1
        self.tracks = [t for t in self.tracks
                       if t.misses <= (self.max_misses if t.confirmed else 0)]
        for t in self.tracks:
            t.history.append(t.position)
        return [t for t in self.tracks if t.confirmed]
