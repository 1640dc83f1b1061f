"""Where the live frames come from: the synthetic scene in real time, a camera index or a video
file (looped), read one frame ahead in a thread of its own."""

from __future__ import annotations

import time

import numpy as np

from flyingbelt.app.fields import FieldError
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.pipeline import frames_from
from flyingbelt.vision.synthetic import SceneRenderer


class SyntheticSource:
    """The rendered overhead scene in real time (looped): ``truth`` is its ground truth. It is
    seen through the physical camera (centre in the middle, home along +x), whatever the
    installer has set."""

    def __init__(self, fps: float = 12.0) -> None:
        self.scene = SceneRenderer(FisheyeCamera(), fps=fps)
        self.fps = fps
        self.t0 = time.monotonic()

    def now(self) -> float:
        return (time.monotonic() - self.t0) % self.scene.duration_s

    def read(self) -> tuple[float, np.ndarray]:
        t = self.now()
        return t, self.scene.render(t)


class StreamSource:
    """A camera index or a video file (looped), through ``vision.pipeline.frames_from``."""

    def __init__(self, source: str, fps: float = 12.0) -> None:
        self.source, self.fps, self.scene = source, fps, None
        self.t0 = time.monotonic()
        self._it = frames_from(source, fps)
        self.read()  # fails here, with the reason, if the source cannot be opened

    def read(self) -> tuple[float, np.ndarray]:
        try:
            _, frame = next(self._it)
        except StopIteration:
            self._it = frames_from(self.source, self.fps)
            _, frame = next(self._it)
        return time.monotonic() - self.t0, frame


class Prefetch:
    """Reads the next frame in a thread of its own while the last one is being tracked (the
    renderer, OpenCV and numpy release the GIL: two cores, nearly twice the frame rate)."""

    def __init__(self, source) -> None:
        import queue
        import threading

        self.source, self.scene = source, getattr(source, "scene", None)
        self.frames: queue.Queue = queue.Queue(maxsize=1)
        self.error: Exception | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="camera-read", daemon=True)
        self._thread.start()

    def now(self) -> float:
        return self.source.now()

    def _run(self) -> None:
        import queue

        while not self._stop.is_set():
            try:
                item = self.source.read()
            except Exception as e:  # handed to the reader
                self.error = e
                return
            while not self._stop.is_set():
                try:
                    self.frames.put(item, timeout=0.2)
                    break
                except queue.Full:
                    continue

    def read(self, timeout_s: float = 5.0) -> tuple[float, np.ndarray]:
        import queue

        try:
            return self.frames.get(timeout=timeout_s)
        except queue.Empty:
            raise RuntimeError(f"the camera gave no frame within {timeout_s:g} s: "
                               f"{self.error or 'stalled'}") from None

    def close(self) -> None:
        self._stop.set()


def open_source(source: str, fps: float = 12.0):
    source = source.strip()
    if source == "synthetic":
        return SyntheticSource(fps)
    try:
        return StreamSource(source, fps)
    except (ValueError, FileNotFoundError, StopIteration) as e:
        raise FieldError("source", f"cannot open camera source {source!r}: "
                                   f"{e or 'no frames'}") from None
