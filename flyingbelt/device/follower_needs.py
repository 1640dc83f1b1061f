"""Whether a strategy needs the board's quantised follower (firmware 0.3.0 on: HELLO says
``follower=quantised``; ``firmware/core/follower.h``).

A move of D through a class's taps h asks the stage for the acceleration

    a = D·max_i |h_i − h_{i−1}| / Ts²        (ends included: h_{−1} = h_n = 0),

largest for the largest increment routed to the class: its upper edge, and for the last class
π (the limiter takes the shortest way round; no increment is larger than half a turn).

The rounded follower (0.2.0 and before) tracks the whole-step reference only where its rounded
second difference stays within a_max·Ts²; that holds for any smooth reference within
``Limits.a_margin(Ts)``·a_max (½ at 720°/s², 10 000 steps/rev, 10 ms). The quantised rule also
tracks a smooth reference that keeps a_max itself. So a class needs the quantised follower
where a_margin·a_max < a ≤ a_max: it was designed for it (``QUANTISED_A_MARGIN``), and an old
board falls back to its trapezoid on the class's large moves and lags degrees behind. A class
above a_max (a plain H2 shaper's first taps) is followed by neither rule on its largest moves:
both boards fall back alike, so it does not need the new one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flyingbelt.moves.minimax import Limits
from flyingbelt.moves.strategy import MoveStrategy
from flyingbelt.planning import STEPS_PER_REV
from flyingbelt.units import DEG

#: The firmware's stage limits where no LIMITS was sent (``controller.h``) [rad/s, rad/s²].
FIRMWARE_V_MAX = 180.0 * DEG
FIRMWARE_A_MAX = 720.0 * DEG
#: Relative slack on both bounds: a design's taps are renormalised to sum to one after its LP,
#: which moves its steepest difference by up to ~5e-4 of itself (the minimax class: 0.50024·a).
DESIGN_TOLERANCE = 1e-3


@dataclass(frozen=True)
class ClassDemand:
    """One class's largest acceleration [rad/s²] against what each follower rule tracks."""

    index: int           # 0 for the first class
    move_rad: float      # the largest increment routed to it
    accel: float         # the acceleration that move asks for
    rounded_max: float   # the most the rounded follower tracks: a_margin·a_max
    a_max: float         # the most the quantised follower tracks

    @property
    def needs_quantised(self) -> bool:
        slack = 1.0 + DESIGN_TOLERANCE
        return self.rounded_max * slack < self.accel <= self.a_max * slack


def class_accel(taps: np.ndarray, move_rad: float, ts_s: float) -> float:
    """The largest acceleration a move of ``move_rad`` through ``taps`` asks for [rad/s²]."""
    h = np.concatenate([[0.0], np.asarray(taps, dtype=float), [0.0]])
    return float(move_rad * np.max(np.abs(np.diff(h))) / ts_s**2)


def rounded_fraction(limits: Limits, ts_s: float) -> float:
    """The fraction of a_max the rounded follower tracks (none where a_max·Ts² is under two
    steps: the rounding alone uses it all)."""
    try:
        return limits.a_margin(ts_s)
    except ValueError:
        return 0.0


def class_demands(strategy: MoveStrategy, limits: Limits) -> list[ClassDemand]:
    """Every class's demand, class 0 first."""
    ts = strategy.ts_s
    moves = [min(e, math.pi) for e in (*strategy.edges_rad, math.pi)]
    rounded = rounded_fraction(limits, ts) * limits.a_max
    return [ClassDemand(k, d, class_accel(s.taps, d, ts), rounded, limits.a_max)
            for k, (s, d) in enumerate(zip(strategy.shapers, moves, strict=True))]


def quantised_classes(strategy: MoveStrategy, v_max_rad_s: float = FIRMWARE_V_MAX,
                      a_max_rad_s2: float = FIRMWARE_A_MAX,
                      steps_per_rev: int = STEPS_PER_REV) -> list[ClassDemand]:
    """The classes that only the quantised follower tracks on their largest moves."""
    limits = Limits(v_max_rad_s, a_max_rad_s2, steps_per_rev)
    return [d for d in class_demands(strategy, limits) if d.needs_quantised]


def needs_quantised_follower(strategy: MoveStrategy, v_max_rad_s: float = FIRMWARE_V_MAX,
                             a_max_rad_s2: float = FIRMWARE_A_MAX,
                             steps_per_rev: int = STEPS_PER_REV) -> bool:
    """Whether any class of ``strategy`` needs the quantised follower (see the module)."""
    return bool(quantised_classes(strategy, v_max_rad_s, a_max_rad_s2, steps_per_rev))
