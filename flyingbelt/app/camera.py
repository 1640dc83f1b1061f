"""The camera as the installer sets it: the belt's centre and home direction and the region of
interest by clicking on the image, the interaction range; one live tracking step per frame
(``flyingbelt.vision``'s detector, tracker, geometry and policy) and the annotated view. The
frames come from ``flyingbelt.app.sources``."""

from __future__ import annotations

import math
from dataclasses import replace

import cv2
import numpy as np

from flyingbelt.app.fields import FieldError
from flyingbelt.vision.config import VisionConfig
from flyingbelt.vision.detect import BackgroundSubtraction
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.monitor import annotate
from flyingbelt.vision.pipeline import FrameRecord
from flyingbelt.vision.policy import FollowPolicy

CLICK_MODES = ("set centre", "set home direction", "add region point",
               "move nearest region point", "delete nearest region point")


class CameraModel:
    """The installer's view of the camera; ``cfg`` is what ``vision.toml`` holds."""

    def __init__(self, cfg: VisionConfig, range_m: float = 5.0) -> None:
        self.cfg, self.range_m = cfg, range_m
        self.draft: list[tuple[float, float]] = list(cfg.camera.roi_px)

    @property
    def camera(self) -> FisheyeCamera:
        return self.cfg.camera

    def _set_camera(self, **kw) -> None:
        self.cfg = replace(self.cfg, camera=replace(self.cfg.camera, **kw))

    def click(self, mode: str, u: float, v: float) -> str:
        """Apply a click at pixel (u, v); returns what changed, in words."""
        cam = self.camera
        if not (0 <= u < cam.width and 0 <= v < cam.height):
            raise FieldError("click", f"({u:.0f}, {v:.0f}) is outside the image")
        if mode == "set centre":
            self._set_camera(cx=float(u), cy=float(v))
            return f"centre set to ({u:.0f}, {v:.0f}) px"
        if mode == "set home direction":
            if math.hypot(u - cam.cx, v - cam.cy) < 5:
                raise FieldError("click", "click farther from the centre to set the home "
                                          "direction")
            home = math.atan2(-(v - cam.cy), u - cam.cx)  # counter-clockwise as displayed
            self._set_camera(home_rad=home)
            return f"home direction set to {math.degrees(home):.1f}°"
        if mode == "add region point":
            self.draft.append((float(u), float(v)))
        elif mode in ("move nearest region point", "delete nearest region point"):
            if not self.draft:
                raise FieldError("click", "the region has no points yet: add some first")
            k = int(np.argmin([math.hypot(u - a, v - b) for a, b in self.draft]))
            if mode.startswith("move"):
                self.draft[k] = (float(u), float(v))
            else:
                del self.draft[k]
        else:
            raise FieldError("click", f"unknown click mode {mode!r}")
        return self._apply_draft()

    def clear_region(self) -> str:
        self.draft = []
        return self._apply_draft()

    def _apply_draft(self) -> str:
        if len(self.draft) >= 3:
            poly = np.array(self.draft, np.float32)
            if abs(cv2.contourArea(poly)) < 100:
                return f"region: {len(self.draft)} points, too small to use yet"
            self._set_camera(roi_px=tuple(self.draft))
            return f"region: {len(self.draft)} points"
        self._set_camera(roi_px=())
        if self.draft:
            return f"region: {len(self.draft)} point(s), add {3 - len(self.draft)} more"
        return "region: the whole image"

    def set_range(self, range_m) -> None:
        from flyingbelt.app.settings import APP_LIMITS

        self.range_m = APP_LIMITS["range_m"].check("range_m", range_m)


class LiveTracker:
    """One frame at a time: detect → track → visitors in the region and range → the policy.
    The camera and policy values are read every frame, so the installer's changes apply at
    once without losing the tracks."""

    def __init__(self, model: CameraModel, fps: float = 12.0, detector=None) -> None:
        from flyingbelt.vision.track import Tracker

        self.model = model
        self.detector = detector or BackgroundSubtraction()
        self.tracker = Tracker(1.0 / fps)
        self.policy: FollowPolicy = model.cfg.policy()
        self.target: float | None = None

    def _sync_policy(self) -> None:
        p, cfg = self.policy, self.model.cfg
        p.threshold_rad = math.radians(cfg.threshold_deg)
        p.idle_delay_s = cfg.idle_delay_s
        p.idle_angle_rad = math.radians(cfg.idle_deg)

    def step(self, t: float, frame: np.ndarray):
        self._sync_policy()
        cam, reach = self.model.camera, self.model.range_m
        tracks = self.tracker.update(self.detector.detect(frame))
        visitors = []
        for tr in tracks:
            u, v = tr.position
            if cam.in_roi(u, v):
                angle, dist = cam.to_floor(u, v)
                if dist <= reach:
                    visitors.append((tr.tid, angle, dist, u, v))
        sent = self.policy.update(t, [(i, a, d) for i, a, d, _, _ in visitors])
        self.target = sent if sent is not None else self.target
        return FrameRecord(t, visitors, self.policy.chosen, sent, self.target), tracks


def draw(frame: np.ndarray, model: CameraModel, record, tracks) -> np.ndarray:
    """The monitor's annotation, plus the centre, the home direction, the region's points
    and the range circle."""
    img = annotate(frame, model.camera, record, tracks)
    cam = model.camera
    c = (int(cam.cx), int(cam.cy))
    cv2.drawMarker(img, c, (255, 255, 0), cv2.MARKER_CROSS, 16, 2)
    h = cam.home_rad
    cv2.line(img, c, (int(c[0] + 40 * math.cos(h)), int(c[1] - 40 * math.sin(h))),
             (255, 255, 0), 1)
    r = int(cam.f_px * math.atan2(model.range_m, cam.height_m))
    cv2.circle(img, c, r, (200, 200, 200), 1)
    for u, v in model.draft:
        cv2.circle(img, (int(u), int(v)), 4, (255, 200, 0), -1)
    return img


def jpeg(img: np.ndarray, quality: int = 80) -> bytes:
    ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise RuntimeError("JPEG encoding failed")
    return buf.tobytes()
