"""What the belt does with what the camera sees (paper §III): face the visitor nearest the
belt's centre; send a new angle only when it changed by more than a threshold; after a delay
with nobody in the region, return to the idle angle."""

from __future__ import annotations

import math
from dataclasses import dataclass


def wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


@dataclass
class FollowPolicy:
    threshold_rad: float = math.radians(2.0)
    idle_delay_s: float = 10.0
    idle_angle_rad: float = 0.0
    last_sent: float | None = None
    last_seen_s: float = -math.inf
    chosen: int | None = None

    def update(self, t_s: float, visitors: list[tuple[int, float, float]]) -> float | None:
        """``visitors``: (id, angle [rad], floor distance [m]) inside the region. Returns the
        angle to send now, or None (nothing changed enough)."""
        if visitors:
            tid, angle, _ = min(visitors, key=lambda v: v[2])
            self.chosen, self.last_seen_s = tid, t_s
            target = angle
        elif t_s - self.last_seen_s >= self.idle_delay_s:
            self.chosen, target = None, self.idle_angle_rad
        else:
            return None  # somebody was here a moment ago: hold
        if self.last_sent is None or abs(wrap(target - self.last_sent)) > self.threshold_rad:
            self.last_sent = target
            return target
        return None
