"""The twin's video: the rendered scene (the same frames the vision saw), the ground truth's
visitors (the followed one ringed), the vision's target and each strategy's buckle direction
ε2 drawn from the belt's centre (OpenCV ``VideoWriter``: .mp4 or .avi)."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from flyingbelt.twin import scene
from flyingbelt.twin.crowd import BELT_KEEP_OUT_M
from flyingbelt.twin.targets import TICK_S

SCALE = 2  # frames are drawn at twice the camera's resolution
COLORS = ((0, 0, 255), (255, 128, 0), (0, 200, 0), (0, 220, 255), (255, 0, 255), (255, 255, 255),
          (0, 128, 255), (160, 160, 0))  # BGR, one per strategy the twin knows


def _arrow(img, camera, belt, angle_rad: float, length: int, color, width: int) -> None:
    a = angle_rad + camera.home_rad
    u, v = camera.world_to_pixel(belt.x_m, belt.y_m)
    c = (int(SCALE * u), int(SCALE * v))
    end = (int(c[0] + length * math.cos(a)), int(c[1] - length * math.sin(a)))
    cv2.arrowedLine(img, c, end, color, width, tipLength=0.2)


def draw(frame: np.ndarray, t: float, result) -> np.ndarray:
    cam = result.camera
    img = cv2.resize(frame, None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
    if cam.roi_px:  # the room's walls
        walls = (SCALE * np.array(cam.roi_px)).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(img, [walls], True, (255, 200, 0), 1)
    for b in result.belts:
        ring = [cam.world_to_pixel(b.x_m + BELT_KEEP_OUT_M * math.cos(a),
                                   b.y_m + BELT_KEEP_OUT_M * math.sin(a))
                for a in np.linspace(0, 2 * math.pi, 24)]
        cv2.polylines(img, [(SCALE * np.array(ring)).astype(np.int32).reshape(-1, 1, 2)], True,
                      (200, 200, 200), 1)  # the belt
    k = min(round(t / TICK_S), result.t.size - 1)
    who = result.followed[k]
    for pid, x, y in result.crowd.present(t):
        u, v = cam.world_to_pixel(x, y)
        cv2.circle(img, (int(SCALE * u), int(SCALE * v)), 14 if pid == who else 8,
                   (255, 255, 255), 2 if pid == who else 1)
    names = list(dict.fromkeys(r.name.split(" @ ")[0] for r in result.runs.values()))
    for run in result.runs.values():
        _arrow(img, cam, run.belt, float(run.targets_rad[k]), 90, (160, 160, 160), 1)
        color = COLORS[names.index(run.name.split(" @ ")[0]) % len(COLORS)]
        _arrow(img, cam, run.belt, float(run.sim.epsilon2[min(k, run.sim.t.size - 1)]), 70,
               color, 2)
    for j, name in enumerate(names):
        cv2.putText(img, name, (8, 18 + 16 * j), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    COLORS[j % len(COLORS)], 1)
    cv2.putText(img, f"t = {t:4.1f} s", (8, img.shape[0] - 10), cv2.FONT_HERSHEY_SIMPLEX,
                0.5, (255, 255, 255), 1)
    return img


def write(result, path: str | Path) -> Path:
    """Render the scene again (same seed, same frames) with the belts drawn on it."""
    path = Path(path)
    cfg = result.config
    fourcc = cv2.VideoWriter_fourcc(*("mp4v" if path.suffix.lower() == ".mp4" else "MJPG"))
    size = (SCALE * result.camera.width, SCALE * result.camera.height)
    writer = cv2.VideoWriter(str(path), fourcc, cfg.fps, size)
    if not writer.isOpened():
        raise OSError(f"cannot write the video {path}")
    try:
        for t, frame in scene.frames(result.crowd, cfg.duration_s, cfg.fps, result.camera,
                                     cfg.seed):
            writer.write(draw(frame, t, result))
    finally:
        writer.release()
    return path
