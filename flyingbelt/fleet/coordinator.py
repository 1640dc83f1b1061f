"""The coordinator: every camera → one floor map → each belt faces its own nearest visitor.

Vision runs once per camera frame (detector and tracker per camera, ``FloorMap`` across
them); each belt has its own ``FollowPolicy`` (threshold, idle return) on the visitors'
angles and distances from that belt. ``TargetStreamer`` sends every belt its held target at
100 Hz (QoS 0, with the sender's time and a sequence number), in its own thread, so that a
slow vision frame never delays the stream.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.fusion import FloorMap, Visitor
from flyingbelt.fleet.installation import Camera, Installation
from flyingbelt.fleet.nodelay import no_nagle
from flyingbelt.vision.detect import BackgroundSubtraction
from flyingbelt.vision.policy import FollowPolicy
from flyingbelt.vision.track import Tracker


class FloorVision:
    """Frames of all cameras at one instant → the visitors on the floor."""

    def __init__(self, cameras: Iterable[Camera], fps: float = 10.0, gate_m: float = 0.7,
                 coast_s: float = 2.0) -> None:
        self.cameras = {c.id: c for c in cameras}
        self.detectors = {cid: BackgroundSubtraction() for cid in self.cameras}
        self.trackers = {cid: Tracker(1.0 / fps) for cid in self.cameras}
        self.map = FloorMap(gate_m, coast_s)

    def observe(self, frames: dict[str, np.ndarray]) -> list[tuple[str, int, float, float]]:
        obs = []
        for cid, frame in frames.items():
            cam = self.cameras[cid]
            for tr in self.trackers[cid].update(self.detectors[cid].detect(frame)):
                u, v = tr.position
                if not cam.model.in_roi(u, v):
                    continue
                p = cam.to_floor(u, v)
                if p is not None:
                    obs.append((cid, tr.tid, *p))
        return obs

    def step(self, t_s: float, frames: dict[str, np.ndarray]) -> list[Visitor]:
        return self.map.update(t_s, self.observe(frames))


@dataclass(frozen=True)
class Step:
    t: float
    visitors: list[tuple[int, float, float, int]]  # gid, x, y [m], cameras seeing it
    targets: dict[str, float | None]           # belt → its held target [rad]
    chosen: dict[str, int | None]              # belt → the visitor it faces


class BeltPolicies:
    def __init__(self, inst: Installation, threshold_rad: float = math.radians(2.0),
                 idle_delay_s: float = 10.0) -> None:
        self.belts = inst.belts
        self.policies = {b.id: FollowPolicy(threshold_rad, idle_delay_s, b.idle_rad)
                         for b in inst.belts}
        self.targets: dict[str, float | None] = {b.id: None for b in inst.belts}

    def update(self, t_s: float, visitors: list[Visitor]) -> dict[str, float | None]:
        for b in self.belts:
            seen = [(v.gid, b.angle_to(v.x_m, v.y_m), math.hypot(v.x_m - b.x_m, v.y_m - b.y_m))
                    for v in visitors]
            sent = self.policies[b.id].update(t_s, seen)
            if sent is not None:
                self.targets[b.id] = sent
        return dict(self.targets)


class TargetStreamer:
    """Every belt's held target at ``rate_hz``, each frame ``<t_us> T <seq> <deg>*HH``."""

    def __init__(self, client, belts: list[str], root: str = tp.ROOT,
                 rate_hz: float = 100.0) -> None:
        self.client, self.belts, self.root, self.rate_hz = client, belts, root, rate_hz
        self.topics = {b: tp.topic(b, "target", root) for b in belts}
        self.targets: dict[str, float | None] = dict.fromkeys(belts)
        self.seq = dict.fromkeys(belts, 0)
        self.sent = dict.fromkeys(belts, 0)
        self.late_ticks = 0
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        no_nagle(client)

    def set(self, belt: str, angle_rad: float | None) -> None:
        self.targets[belt] = angle_rad

    def tick(self) -> None:
        for b in self.belts:
            a = self.targets[b]
            if a is None:
                continue
            self.seq[b] += 1
            payload = tp.encode_target(time.time_ns() // 1000, self.seq[b], math.degrees(a))
            if self.client.publish(self.topics[b], payload, 0).rc == 0:
                self.sent[b] += 1

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        t_next = time.perf_counter()
        while not self._stop.is_set():
            self.tick()
            t_next += period
            delay = t_next - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            elif delay < -period:  # never a burst to catch up
                self.late_ticks += 1
                t_next = time.perf_counter()

    def start(self) -> TargetStreamer:
        self._thread = threading.Thread(target=self._run, name="targets", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2)


def run_vision(inst: Installation, frames: Iterable[tuple[float, dict[str, np.ndarray]]],
               fps: float = 10.0, streamer: TargetStreamer | None = None,
               realtime: bool = False, on_step: Callable[[Step], None] | None = None
               ) -> list[Step]:
    """The coordinator's loop: each instant's frames → floor map → per-belt targets (to the
    streamer, if any). ``realtime`` paces the frames at ``fps``."""
    vision = FloorVision(inst.cameras, fps)
    policies = BeltPolicies(inst)
    steps: list[Step] = []
    t0 = time.perf_counter()
    for t, views in frames:
        if realtime:
            delay = t0 + t - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
        visitors = vision.step(t, views)
        targets = policies.update(t, visitors)
        if streamer is not None:
            for b, a in targets.items():
                streamer.set(b, a)
        step = Step(t, [(v.gid, v.x_m, v.y_m, len(v.cameras)) for v in visitors], targets,
                    {b: p.chosen for b, p in policies.policies.items()})
        steps.append(step)
        if on_step is not None:
            on_step(step)
    return steps
