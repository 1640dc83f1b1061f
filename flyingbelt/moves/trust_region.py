"""The trust-region loop the sequential convex class designs share (``gentle``, ``calm``).

Each step solves the convex problem linearised at x within ``radius`` of it; the step is taken
when the true merit fell, and the region then grows by half, else it halves. It stops after
``iters`` steps or when the region is a millionth of ``radius_max``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

Solve = Callable[[np.ndarray, float], "np.ndarray | None"]


def descend(solve: Solve, merit: Callable[[np.ndarray], float], x: np.ndarray, radius: float,
            radius_max: float, iters: int, progress=None) -> np.ndarray:
    """The knots after at most ``iters`` trust-region steps from x (``solve(x, r)``: the
    linearised problem's answer within r of x, or None if it did not solve)."""
    current = merit(x)
    for _ in range(iters):
        trial = solve(x, radius)
        if progress is not None:
            progress.update(1)
        value = merit(trial) if trial is not None else math.inf
        if value < current:
            x, current, radius = trial, value, min(1.5 * radius, radius_max)
        else:
            radius /= 2
        if radius < 1e-6 * radius_max:
            break
    return x
