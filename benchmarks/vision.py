"""Frames per second of the default detector + tracker + policy at 640×480, and the latency
from a frame to its command (median of 5 runs over 300 pre-rendered frames), against the
detector alone in the same process. Run: .venv/bin/python benchmarks/vision.py
"""

import itertools
import math
import statistics
import time

import numpy as np

from flyingbelt.vision.detect import BackgroundSubtraction
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.pipeline import track_frames
from flyingbelt.vision.synthetic import SceneRenderer


def main() -> None:
    cam = FisheyeCamera(width=640, height=480)
    scene = SceneRenderer(cam, duration_s=30.0)
    frames = list(scene.frames())  # rendering is not what we measure
    full, det_only, latency = [], [], []
    for _ in range(5):
        stamps: list[float] = []
        t0 = time.perf_counter()
        track_frames(frames, cam, fps=scene.fps,
                     on_frame=lambda *_, s=stamps: s.append(time.perf_counter()))
        full.append(len(frames) / (time.perf_counter() - t0))
        # frame k's command is ready when its callback runs; its processing began after k − 1's
        latency.append(statistics.median(b - a for a, b in itertools.pairwise(stamps)))
        det = BackgroundSubtraction()
        t0 = time.perf_counter()
        for _, f in frames:
            det.detect(f)
        det_only.append(len(frames) / (time.perf_counter() - t0))
    fps, fps_det = statistics.median(full), statistics.median(det_only)
    print(f"640x480: detector + tracker + policy {fps:.0f} fps (median of 5; target >= 60), "
          f"detector alone {fps_det:.0f} fps (ratio {fps_det / fps:.2f})")
    print(f"frame -> command latency: {1e3 * statistics.median(latency):.1f} ms per frame "
          "(median; target <= 20 ms)")
    records = track_frames(frames, cam, fps=scene.fps)
    errs = []
    for r in records:
        people = scene.truth(r.t)
        if r.t < 5 or not people:  # the first visitor enters at 3 s
            continue
        _, x, y = min(people, key=lambda p: math.hypot(p[1], p[2]))
        errs.append(abs(math.degrees(math.remainder(r.target - math.atan2(y, x), 2 * math.pi))))
    errs = np.array(errs)
    print(f"accuracy on the 30 s scene: the target within 5 deg of the nearest visitor in "
          f"{100 * np.mean(errs < 5):.1f} % of frames, rms error {np.sqrt(np.mean(errs**2)):.2f} "
          "deg (target <= 3)")


if __name__ == "__main__":
    main()
