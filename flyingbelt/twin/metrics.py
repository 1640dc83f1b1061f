"""What the twin measures, per strategy, on the ticks t_k = k·10 ms while somebody is being
followed ("tracking": the ground truth has a visitor in the camera's view; the followed visitor
is the one nearest the belt, the policy the vision applies).

* **facing error** e(t) = wrap(ε2(t) − φ(t)) between the buckle's azimuth ε2 (the nonlinear
  model's, eq. mod_1b) and the ground-truth bearing φ of the followed visitor: rms and 95th
  percentile of |e| over the tracking ticks [deg]. It contains everything: the vision's error,
  the shaper's delay, the follower's limits and the belt's own vibration.
* **vibration**: the residual torsion α − ε2 and the twist (the belt's yaw relative to the
  rotor) about their values at rest (t = 0): rms (√ of the mean square) and peak (max |·|) over
  the tracking ticks [deg].
* **nutation**: ϑ2 − ϑ2,eq, rms and peak over the tracking ticks [deg].
* **slack**: how long any cable was slack (tension ≤ 0) over the whole run [s]: the rigid-
  cable model does not hold there, and the figures of that strategy only say "far too much".
* **lag**: the delay τ ∈ [0, 5 s] (10 ms grid) that minimises the rms of wrap(ε2(t) − φ(t − τ))
  over the ticks where both t and t − τ are tracking: how far behind its visitor the buckle is.
* **turn latency**: at each change of the followed visitor whose bearing jumps by more than
  20° (a newcomer nearer the belt), the time until |e| ≤ 5° first; the median over such
  changes [s] (NaN if there is none, the run's end if the belt never faces them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flyingbelt.model.simulate import SimResult
from flyingbelt.moves.settle import twist
from flyingbelt.twin.targets import TICK_S

FACE_TOL_RAD = math.radians(5.0)
JUMP_RAD = math.radians(20.0)
MAX_LAG_S = 5.0


def wrap(a):
    return np.arctan2(np.sin(a), np.cos(a))


def rms(y: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(y)))) if y.size else math.nan


def peak(y: np.ndarray) -> float:
    return float(np.max(np.abs(y))) if y.size else math.nan


def facing_error(epsilon2: np.ndarray, bearing: np.ndarray) -> np.ndarray:
    """wrap(ε2 − φ) [rad] (NaN where nobody is followed)."""
    return wrap(np.asarray(epsilon2) - np.asarray(bearing))


def lag_s(epsilon2: np.ndarray, bearing: np.ndarray, max_lag_s: float = MAX_LAG_S) -> float:
    """The delay τ minimising rms wrap(ε2(t) − φ(t − τ)) (see the module's doc)."""
    best, best_tau = math.inf, math.nan
    n = round(max_lag_s / TICK_S)
    for j in range(min(n, bearing.size - 1) + 1):
        e = wrap(epsilon2[j:] - bearing[:bearing.size - j])
        e = e[np.isfinite(e)]
        if e.size == 0:
            continue
        r = rms(e)
        if r < best:
            best, best_tau = r, j * TICK_S
    return best_tau


def turn_latencies(epsilon2: np.ndarray, bearing: np.ndarray, who: np.ndarray) -> list[float]:
    """Per change of followed visitor with a bearing jump > 20°: the time to face them [s]."""
    out = []
    e = np.abs(facing_error(epsilon2, bearing))
    for k in np.flatnonzero((who[1:] != who[:-1]) & (who[1:] >= 0) & (who[:-1] >= 0)) + 1:
        if abs(wrap(bearing[k] - bearing[k - 1])) <= JUMP_RAD:
            continue
        inside = np.flatnonzero(e[k:] <= FACE_TOL_RAD)
        out.append((inside[0] if inside.size else e.size - k) * TICK_S)
    return out


@dataclass(frozen=True)
class TwinMetrics:
    """One strategy's figures (degrees and seconds; see the module's doc)."""

    strategy: str
    facing_rms_deg: float
    facing_p95_deg: float
    torsion_rms_deg: float
    torsion_peak_deg: float
    twist_rms_deg: float
    twist_peak_deg: float
    nutation_rms_deg: float
    nutation_peak_deg: float
    lag_s: float
    turn_latency_s: float
    slack_s: float


def measure(name: str, res: SimResult, bearing: np.ndarray, who: np.ndarray) -> TwinMetrics:
    n = min(res.t.size, bearing.size)
    eps, bearing, who = res.epsilon2[:n], bearing[:n], who[:n]
    track = who >= 0
    e = np.abs(facing_error(eps, bearing))[track]
    tors = (res.torsion_error - res.torsion_error[0])[:n][track]
    tw = (twist(res) - twist(res)[0])[:n][track]
    nut = res.nutation_error[:n][track]
    turns = turn_latencies(eps, bearing, who)
    d = math.degrees
    return TwinMetrics(name, d(rms(e)), d(float(np.percentile(e, 95))) if e.size else math.nan,
                       d(rms(tors)), d(peak(tors)), d(rms(tw)), d(peak(tw)), d(rms(nut)),
                       d(peak(nut)), lag_s(eps, bearing),
                       float(np.median(turns)) if turns else math.nan,
                       float(np.sum(np.any(res.tensions_N <= 0, axis=0))) * TICK_S)
