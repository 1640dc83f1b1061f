"""The K-FIR router: each target increment goes to one of K shapers, chosen by its size.

The FIR is linear, so a shaped reference can be split by where its input's changes came from:
with ``u_k`` the running sum of the increments routed to class ``k`` (class 0 also carries the
starting position),

    y = Σ_k h_k * u_k,      Σ_k u_k = the target,

and every class's taps sum to one, so once every class has been still for its length,
y equals the target. A new target mid-move is one more increment; the work per tick is
Σ_k n_k multiply-adds at most (classes whose input has not changed for n_k ticks could be
skipped: their output is their input times Σh_k).

``RouterStream`` is the firmware's arithmetic (float32 per class exactly as ``ShaperStream``,
the class outputs summed in class order in float32); ``route_filter`` is the float64 form.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flyingbelt.shaping import Shaper, ShaperStream


def route_index(increment_rad: float, edges_rad: Sequence[float]) -> int:
    """The class of an increment: k such that edges[k−1] < |Δ| ≤ edges[k] (class 0 takes
    |Δ| ≤ edges[0]; anything above the last edge goes to the last class). ``edges_rad`` are the
    K − 1 upper bounds of all classes but the last, increasing."""
    size = abs(float(increment_rad))
    if not np.isfinite(size):
        raise ValueError(f"the increment must be finite, got {increment_rad!r}")
    return int(np.searchsorted(np.asarray(edges_rad, dtype=float), size, side="left"))


def check_edges(edges_rad: Sequence[float], n_classes: int) -> None:
    """K classes need K − 1 strictly increasing, positive, finite edges."""
    e = np.asarray(edges_rad, dtype=float)
    if e.ndim != 1 or e.size != n_classes - 1:
        raise ValueError(f"{n_classes} shapers need {n_classes - 1} edges, got {e.size}")
    if not (np.all(np.isfinite(e)) and np.all(e > 0) and np.all(np.diff(e) > 0)):
        raise ValueError(f"edges must be finite, positive and increasing, got {list(e)}")


def split_targets(targets: np.ndarray, edges_rad: Sequence[float], n_classes: int,
                  initial: float | None = None) -> np.ndarray:
    """The class inputs u_k (rows) for a target sequence: each change of the target is routed
    whole to one class by its size; class 0 starts at ``initial`` (default: the first target)."""
    targets = np.asarray(targets, dtype=float)
    check_edges(edges_rad, n_classes)
    u = np.zeros((n_classes, targets.size))
    start = targets[0] if initial is None else float(initial)
    level = np.zeros(n_classes)
    level[0] = start
    previous = start
    for i, x in enumerate(targets):
        d = x - previous
        if d != 0.0:
            level[route_index(d, edges_rad)] += d
            previous = x
        u[:, i] = level
    return u


def route_filter(shapers: Sequence[Shaper], edges_rad: Sequence[float], targets: np.ndarray,
                 initial: float | None = None) -> np.ndarray:
    """The routed, shaped reference in float64: Σ_k h_k * u_k (every class at rest before the
    signal starts)."""
    ts = {s.ts_s for s in shapers}
    if len(ts) != 1:
        raise ValueError(f"all shapers must share one Ts, got {sorted(ts)}")
    u = split_targets(targets, edges_rad, len(shapers), initial)
    start = float(np.asarray(targets, dtype=float)[0]) if initial is None else float(initial)
    return sum(s.filter(u[k], initial=start if k == 0 else 0.0) for k, s in enumerate(shapers))


class RouterStream:
    """The router sample by sample with the firmware's float32 arithmetic: ``step(target)``
    routes the change since the previous target, steps every class's ``ShaperStream`` and
    returns their float32 sum (class 0 first)."""

    def __init__(self, shapers: Sequence[Shaper], edges_rad: Sequence[float],
                 initial: float = 0.0) -> None:
        if not shapers:
            raise ValueError("the router needs at least one shaper")
        check_edges(edges_rad, len(shapers))
        self.edges = tuple(float(e) for e in edges_rad)
        self.streams: list[ShaperStream] = [
            s.stream(initial if k == 0 else 0.0) for k, s in enumerate(shapers)]
        self.inputs = np.zeros(len(shapers), dtype=np.float32)
        self.inputs[0] = np.float32(initial)
        self.previous = np.float32(initial)

    def step(self, target: float) -> float:
        x = np.float32(target)
        d = np.float32(x - self.previous)
        if d != 0:
            k = route_index(float(d), self.edges)
            self.inputs[k] = np.float32(self.inputs[k] + d)
            self.previous = x
        acc = np.float32(0.0)
        for k, stream in enumerate(self.streams):
            acc = np.float32(acc + np.float32(stream.step(float(self.inputs[k]))))
        return float(acc)

    def run(self, targets) -> np.ndarray:
        return np.array([self.step(x) for x in targets], dtype=np.float32)
