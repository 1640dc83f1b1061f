"""The monitor: frames annotated with boxes, IDs, the chosen visitor, the angle and the region,
written as PNG or video."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from flyingbelt.vision.geometry import FisheyeCamera


def annotate(frame: np.ndarray, camera: FisheyeCamera, record, tracks) -> np.ndarray:
    img = frame.copy() if frame.ndim == 3 else cv2.cvtColor(frame, cv2.COLOR_GRAY2BGR)
    if camera.roi_px:
        pts = np.array(camera.roi_px, np.int32).reshape(-1, 1, 2)
        cv2.polylines(img, [pts], True, (255, 200, 0), 1)
    c = (int(camera.cx), int(camera.cy))
    for tr in tracks:
        u, v = (int(p) for p in tr.position)
        chosen = tr.tid == record.chosen
        color = (0, 0, 255) if chosen else (0, 255, 0)
        cv2.rectangle(img, (u - 12, v - 12), (u + 12, v + 12), color, 2 if chosen else 1)
        cv2.putText(img, str(tr.tid), (u + 14, v), cv2.FONT_HERSHEY_SIMPLEX, 0.45, color, 1)
    if record.target is not None:
        a = record.target + camera.home_rad
        end = (int(c[0] + 60 * math.cos(a)), int(c[1] - 60 * math.sin(a)))
        cv2.arrowedLine(img, c, end, (0, 0, 255), 2)
        cv2.putText(img, f"{math.degrees(record.target):+.1f} deg", (8, 20),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 255), 1)
    cv2.putText(img, f"t={record.t:.1f}s", (8, img.shape[0] - 8), cv2.FONT_HERSHEY_SIMPLEX,
                0.45, (255, 255, 255), 1)
    return img


class VideoMonitor:
    """Collects annotated frames into a video (.avi, MJPG) or a folder of PNGs."""

    def __init__(self, path: str | Path, camera: FisheyeCamera, fps: float = 10.0) -> None:
        self.path, self.cam, self.fps = Path(path), camera, fps
        self.writer = None
        self.count = 0
        if self.path.suffix == "":
            self.path.mkdir(parents=True, exist_ok=True)

    def __call__(self, frame, record, tracks) -> None:
        img = annotate(frame, self.cam, record, tracks)
        if self.path.suffix == "":
            cv2.imwrite(str(self.path / f"frame_{self.count:05d}.png"), img)
        else:
            if self.writer is None:
                codec = "mp4v" if self.path.suffix.lower() == ".mp4" else "MJPG"
                self.writer = cv2.VideoWriter(str(self.path), cv2.VideoWriter_fourcc(*codec),
                                              self.fps, (img.shape[1], img.shape[0]))
            self.writer.write(img)
        self.count += 1

    def close(self) -> None:
        if self.writer is not None:
            self.writer.release()
