"""One floor map from several cameras: each camera's tracks (its own ids) → visitors with one
identity each, also while two overlapping cameras see the same person.

A camera track, once linked to a floor identity, keeps it (the camera's tracker already keeps
a person's id through crossings); a new camera track joins the nearest identity within
``gate_m`` that this camera does not already see (Hungarian assignment), or starts a new one.
When the cameras linked to one identity disagree by more than ``split_m`` (a camera's own
tracker swapped two people in a crossing), the one nearest the identity's prediction
(constant velocity) keeps the link; the others are unlinked and join afresh. An identity
seen by no camera coasts on its prediction for ``coast_s``, so a person walking from one
camera's field into the next keeps their identity across a short blind gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment


@dataclass
class Visitor:
    gid: int
    x_m: float
    y_m: float
    last_seen_s: float
    cameras: set[str] = field(default_factory=set)
    vx: float = 0.0  # smoothed floor velocity [m/s]
    vy: float = 0.0

    def predict(self, t_s: float) -> tuple[float, float]:
        dt = min(t_s - self.last_seen_s, 1.0)
        return self.x_m + self.vx * dt, self.y_m + self.vy * dt


Observation = tuple[str, int, float, float]  # camera id, its track id, floor x, y [m]


class FloorMap:
    def __init__(self, gate_m: float = 0.7, coast_s: float = 2.0, split_m: float = 0.5) -> None:
        self.gate_m, self.coast_s, self.split_m = gate_m, coast_s, split_m
        self.visitors: dict[int, Visitor] = {}
        self.links: dict[tuple[str, int], int] = {}
        self.next_gid = 1

    def update(self, t_s: float, observations: list[Observation]) -> list[Visitor]:
        """One time step; returns the visitors seen now (fused positions)."""
        seen: dict[int, list[Observation]] = {}
        free: list[Observation] = []
        for ob in observations:
            gid = self.links.get((ob[0], ob[1]))
            if gid in self.visitors and not any(o[0] == ob[0] for o in seen.get(gid, [])):
                seen.setdefault(gid, []).append(ob)
            else:
                free.append(ob)
        for gid, obs in seen.items():  # cameras that disagree: one of them swapped people
            xs, ys = [o[2] for o in obs], [o[3] for o in obs]
            if len(obs) < 2 or math.hypot(np.ptp(xs), np.ptp(ys)) <= self.split_m:
                continue
            px, py = self.visitors[gid].predict(t_s)
            obs.sort(key=lambda o: math.hypot(o[2] - px, o[3] - py))
            for o in obs[1:]:
                if math.hypot(o[2] - obs[0][2], o[3] - obs[0][3]) > self.split_m:
                    obs.remove(o)
                    self.links.pop((o[0], o[1]), None)
                    free.append(o)
        self._join(t_s, free, seen)
        now = []
        for gid, obs in seen.items():
            v = self.visitors[gid]
            x, y = float(np.mean([o[2] for o in obs])), float(np.mean([o[3] for o in obs]))
            dt = t_s - v.last_seen_s
            if 0 < dt <= 1.0:  # v ← v + 0.3 (Δx/Δt − v)
                v.vx += 0.3 * ((x - v.x_m) / dt - v.vx)
                v.vy += 0.3 * ((y - v.y_m) / dt - v.vy)
            v.x_m, v.y_m, v.last_seen_s, v.cameras = x, y, t_s, {o[0] for o in obs}
            now.append(v)
        for gid in [g for g, v in self.visitors.items() if t_s - v.last_seen_s > self.coast_s]:
            del self.visitors[gid]
            for key in [k for k, g in self.links.items() if g == gid]:
                del self.links[key]
        return sorted(now, key=lambda v: v.gid)

    def _where(self, gid: int, seen: dict[int, list[Observation]],
               t_s: float) -> tuple[float, float]:
        obs = seen.get(gid)
        if obs:
            return float(np.mean([o[2] for o in obs])), float(np.mean([o[3] for o in obs]))
        return self.visitors[gid].predict(t_s)

    def _join(self, t_s: float, free: list[Observation],
              seen: dict[int, list[Observation]]) -> None:
        """Camera by camera, so that a person first seen by two cameras at once (or coming
        back into both) becomes one visitor."""
        for cam in sorted({ob[0] for ob in free}):
            obs = [ob for ob in free if ob[0] == cam]
            gids = [g for g in self.visitors if not any(o[0] == cam for o in seen.get(g, []))]
            pairs = []
            if gids:
                cost = np.full((len(obs), len(gids)), 1e6)
                for j, gid in enumerate(gids):
                    x, y = self._where(gid, seen, t_s)
                    for i, ob in enumerate(obs):
                        d = math.hypot(ob[2] - x, ob[3] - y)
                        if d <= self.gate_m:
                            cost[i, j] = d
                rows, cols = linear_sum_assignment(cost)
                pairs = [(i, j) for i, j in zip(rows, cols, strict=True) if cost[i, j] < 1e6]
            matched = {i for i, _ in pairs}
            for i, j in pairs:
                self.links[(cam, obs[i][1])] = gids[j]
                seen.setdefault(gids[j], []).append(obs[i])
            for i, ob in enumerate(obs):
                if i not in matched:
                    gid = self.next_gid
                    self.next_gid += 1
                    self.visitors[gid] = Visitor(gid, ob[2], ob[3], t_s)
                    self.links[(cam, ob[1])] = gid
                    seen[gid] = [ob]
