"""When a move has settled: the belt arrived and its vibration stays within a tolerance.

A move to ``target`` has settled at the first time T after which, for the rest of the run,

* |α − target| ≤ tol (the rotor arrived),
* |(α − ε2) − (α − ε2)_rest| ≤ tol (the buckle faces where the rotor does: swing and twist),
* |twist − twist_rest| ≤ tol (the belt's own yaw relative to the rotor),

with tol = 0.5° by default. ``math.inf`` if it is not inside for at least the last
``hold_s`` of the run (default 5 s, longer than two swing periods): the run cannot tell that it
stays, so it has not settled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flyingbelt.units import DEG, rad2deg

SETTLE_TOL_RAD = 0.5 * DEG
HOLD_S = 5.0
ARRIVED_RAD = 0.01 * DEG


def settled_from(t: np.ndarray, y: np.ndarray, tol: float) -> float:
    """First time after which |y| ≤ tol for good; ∞ if the last sample is outside."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.shape != y.shape or t.size == 0:
        raise ValueError("settled_from needs t and y of the same, non-zero length")
    outside = np.flatnonzero(~(np.abs(y) <= tol))  # NaN counts as outside
    if outside.size == 0:
        return float(t[0])
    if outside[-1] == t.size - 1:
        return math.inf
    return float(t[outside[-1] + 1])


@dataclass(frozen=True)
class MoveSettle:
    """A move's settling time [s] and its residuals after the shaper [deg, pk-pk]."""

    move_deg: float
    settle_s: float
    torsion_pkpk_deg: float
    twist_pkpk_deg: float
    nutation_pkpk_deg: float


def twist(res) -> np.ndarray:
    """The belt's yaw relative to the rotor [rad]."""
    return np.unwrap(res.x[:, 3]) - res.alpha[0]


def move_settle(res, target_rad: float, tol: float = SETTLE_TOL_RAD,
                window_from_s: float | None = None, hold_s: float = HOLD_S) -> MoveSettle:
    """The settle time of a simulated move and the pk-pk residuals from ``window_from_s``
    (default: the rotor's arrival, α within 0.01° of its final value for good, as
    ``scenarios`` measures; the last ``hold_s`` of the run if it never arrives)."""
    alpha = res.alpha[0]
    tors = res.torsion_error - res.torsion_error[0]
    tw = twist(res) - twist(res)[0]
    t_settle = max(settled_from(res.t, alpha - target_rad, tol),
                   settled_from(res.t, tors, tol), settled_from(res.t, tw, tol))
    if t_settle > res.t[-1] - hold_s:
        t_settle = math.inf
    arrived = settled_from(res.t, alpha - alpha[-1], ARRIVED_RAD)
    start = window_from_s if window_from_s is not None else \
        (arrived if math.isfinite(arrived) else res.t[-1] - hold_s)
    win = res.t >= start
    return MoveSettle(rad2deg(target_rad), t_settle, rad2deg(float(np.ptp(tors[win]))),
                      rad2deg(float(np.ptp(tw[win]))),
                      rad2deg(float(np.ptp(res.nutation_error[win]))))
