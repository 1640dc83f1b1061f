"""A synthetic installation scene: visitors walking over the floor of several belts, rendered
by every camera of the installation (each through its own fisheye model and pose), with the
floor truth. The rendering is ``vision.synthetic.SceneRenderer``'s, one per camera, fed with
the walkers in that camera's own floor frame."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from flyingbelt.fleet.installation import Camera
from flyingbelt.vision.synthetic import SceneRenderer, Walker, present


def floor_walkers() -> list[Walker]:
    """On the default installation's floor (belts on a 1.5 m grid, x 0…6 m, y 0…4.5 m; two
    cameras over x = 1.5 m and 4.5 m): two people walking the whole length — through both
    cameras' fields and their overlap — in opposite directions, one crossing the floor and
    stopping for 15 s where both cameras see them, one arriving late. Paths keep between the
    belt rows."""
    return [
        Walker(1, (-0.5, 0.75), (6.5, 0.75), 3.0, 31.0),
        Walker(2, (6.5, 3.75), (-0.5, 3.75), 4.0, 32.0),
        Walker(3, (2.25, -0.5), (3.75, 5.0), 6.0, 41.0, pause=(14.0, 29.0)),
        Walker(4, (6.5, 2.25), (0.75, 2.25), 26.0, 48.0),
    ]


class MultiCameraScene:
    def __init__(self, cameras: tuple[Camera, ...] | list[Camera], walkers=None,
                 fps: float = 10.0, duration_s: float = 50.0, seed: int = 0) -> None:
        if not cameras:
            raise ValueError("the installation lists no [[camera]]")
        self.cameras, self.fps, self.duration_s = list(cameras), fps, duration_s
        self.walkers = floor_walkers() if walkers is None else list(walkers)
        self.renderers = {}
        for k, cam in enumerate(self.cameras):
            local = [replace(w, start=cam.to_local(*w.start), stop=cam.to_local(*w.stop))
                     for w in self.walkers]
            self.renderers[cam.id] = SceneRenderer(cam.model, local, seed + k, fps, duration_s)

    def truth(self, t: float) -> list[tuple[int, float, float]]:
        """(id, x_m, y_m) on the floor of everyone present at t."""
        return present(self.walkers, t)

    def frames(self) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        """(t, {camera id: frame}) for the whole scene."""
        for k in range(int(self.duration_s * self.fps)):
            t = k / self.fps
            yield t, {cid: r.render(t) for cid, r in self.renderers.items()}
