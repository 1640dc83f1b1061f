"""The overhead fisheye camera: equidistant projection r = f·θ, looking straight down.

The camera hangs ``height_m`` above the floor on the belt's axis; (cx, cy) is the belt's
centre in the image and ``home_rad`` the belt's home direction. Angles are counter-clockwise
in the image as displayed (x right, y down): φ = atan2(−(y − cy), x − cx), minus the home
direction. A floor point at distance d from the axis appears at r = f·atan(d / H) from the
centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class FisheyeCamera:
    width: int = 640
    height: int = 480
    f_px: float = 150.0  # equidistant focal length [px/rad]: a 180° lens spans r = f·π/2
    cx: float | None = None
    cy: float | None = None
    height_m: float = 2.5  # camera above the floor (the visitor's tracked point) [m]
    home_rad: float = 0.0
    roi_px: tuple[tuple[float, float], ...] = field(default=())  # polygon; empty = whole image

    def __post_init__(self) -> None:
        for name in ("f_px", "height_m"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be > 0, got {v}")
        if self.cx is None:
            object.__setattr__(self, "cx", self.width / 2)
        if self.cy is None:
            object.__setattr__(self, "cy", self.height / 2)

    def to_floor(self, u: float, v: float) -> tuple[float, float]:
        """Pixel → (angle around the belt from home [rad], floor distance from the axis [m])."""
        dx, dy = u - self.cx, v - self.cy
        theta = min(math.hypot(dx, dy) / self.f_px, math.pi / 2 - 1e-6)
        angle = math.atan2(-dy, dx) - self.home_rad  # counter-clockwise as displayed
        return math.atan2(math.sin(angle), math.cos(angle)), self.height_m * math.tan(theta)

    def to_pixel(self, angle_rad: float, distance_m: float) -> tuple[float, float]:
        """(angle from home, floor distance) → pixel; the inverse of ``to_floor``."""
        r = self.f_px * math.atan2(distance_m, self.height_m)
        a = angle_rad + self.home_rad
        return self.cx + r * math.cos(a), self.cy - r * math.sin(a)

    def world_to_pixel(self, x_m: float, y_m: float) -> tuple[float, float]:
        """Floor coordinates (x along home, y 90° counter-clockwise from it) → pixel."""
        return self.to_pixel(math.atan2(y_m, x_m), math.hypot(x_m, y_m))

    def in_roi(self, u: float, v: float) -> bool:
        if not self.roi_px:
            return 0 <= u < self.width and 0 <= v < self.height
        import cv2

        poly = np.array(self.roi_px, dtype=np.float32).reshape(-1, 1, 2)
        return cv2.pointPolygonTest(poly, (float(u), float(v)), False) >= 0
