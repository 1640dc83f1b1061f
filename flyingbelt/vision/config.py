"""``vision.toml``: what the installer sets at the venue (camera, centre, home, region,
threshold, idle angle and delay); degrees at this edge. See ``data/vision.toml``."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

from flyingbelt.io import atomic_write_text
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.policy import FollowPolicy


@dataclass(frozen=True)
class VisionConfig:
    camera: FisheyeCamera
    threshold_deg: float = 2.0
    idle_deg: float = 0.0
    idle_delay_s: float = 10.0

    def policy(self) -> FollowPolicy:
        return FollowPolicy(math.radians(self.threshold_deg), self.idle_delay_s,
                            math.radians(self.idle_deg))


def load_config(path: str | Path | None = None, **overrides) -> VisionConfig:
    """The config in ``path`` (or the defaults), with non-None ``overrides`` (center, home_deg,
    threshold_deg, idle_deg, idle_delay_s) applied on top."""
    doc: dict = {}
    if path is not None:
        try:
            doc = tomllib.loads(Path(path).read_text())
        except FileNotFoundError:
            raise FileNotFoundError(f"vision config not found: {path}") from None
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"vision config {path} is not valid TOML: {e}") from None
    cam = dict(doc.get("camera", {}))
    pol = dict(doc.get("policy", {}))
    unknown = (set(cam) - {"width", "height", "f_px", "height_m", "center", "home_deg", "roi"}) \
        | (set(pol) - {"threshold_deg", "idle_deg", "idle_delay_s"})
    if unknown:
        raise ValueError(f"vision config {path}: unknown key(s) {sorted(unknown)}")
    if overrides.get("center") is not None:
        cam["center"] = overrides["center"]
    if overrides.get("home_deg") is not None:
        cam["home_deg"] = overrides["home_deg"]
    for k in ("threshold_deg", "idle_deg", "idle_delay_s"):
        if overrides.get(k) is not None:
            pol[k] = overrides[k]
    center = cam.get("center")
    if center is not None and len(center) != 2:
        raise ValueError(f"center must be [x, y] pixels, got {center}")
    camera = FisheyeCamera(
        width=int(cam.get("width", 640)), height=int(cam.get("height", 480)),
        f_px=float(cam.get("f_px", 150.0)), height_m=float(cam.get("height_m", 2.5)),
        cx=None if center is None else float(center[0]),
        cy=None if center is None else float(center[1]),
        home_rad=math.radians(float(cam.get("home_deg", 0.0))),
        roi_px=tuple(tuple(map(float, p)) for p in cam.get("roi", ())))
    cfg = VisionConfig(camera, float(pol.get("threshold_deg", 2.0)),
                       float(pol.get("idle_deg", 0.0)), float(pol.get("idle_delay_s", 10.0)))
    if not (cfg.threshold_deg >= 0 and cfg.idle_delay_s >= 0 and abs(cfg.idle_deg) <= 360):
        raise ValueError(f"policy out of range: threshold_deg {cfg.threshold_deg} (>= 0), "
                         f"idle_delay_s {cfg.idle_delay_s} (>= 0), idle_deg {cfg.idle_deg}")
    return cfg


def write_track_log(path: str | Path, records) -> None:
    """``t,angle_deg,visitor_id``: one row per frame, the commanded belt angle (empty before the
    first command), the chosen visitor (empty when idle)."""
    lines = ["t,angle_deg,visitor_id"]
    for r in records:
        angle = "" if r.target is None else f"{math.degrees(r.target):.3f}"
        vid = "" if r.chosen is None else str(r.chosen)
        lines.append(f"{r.t:.3f},{angle},{vid}")
    atomic_write_text(Path(path), "\n".join(lines) + "\n")
