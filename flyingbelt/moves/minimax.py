"""A class shaper whose worst swing over a band of true swing frequencies is smallest.

``moves.direct`` asks the swing integrals of its design move D to vanish (I±(D, ω_s) = 0 and
∂I₊/∂ω = 0) and stalls when the stage's limits leave no exact zero. Here the taps minimise the
worst one instead,

    min max_{ω ∈ ω_s·factors, ±} |I±(D, ω)|      (factors: 0.95, 1, 1.05 by default),

so the answer degrades gracefully with the length and is robust by construction. The torsion
keeps its linear conditions at ZVDD order (``classes.raise_orders``), and the stage's limits
are written on the taps (a move of D through taps h asks for speed h_i·D/Ts and acceleration
(h_i − h_{i−1})·D/Ts²):

    0 ≤ h_i ≤ m_v·v_max·Ts/D,   |h_i − h_{i−1}| ≤ m_a·a_max·Ts²/D   (ends included).

The margins come from the follower's whole-step rounding (``Limits``): a tick's step count is
the rounded reference's first difference, off the smooth one by < 1 step, so the speed needs one
step per tick of margin (m_v = 49/50 at 180°/s, 10 000 steps/rev, 10 ms); its change is a second
difference, off by < 2 steps, and a_max·Ts² is 2 steps at 720°/s², so m_a = ½ (the rounded
change is then < 3 steps: at most 2). With all of a_max the follower falls back to its
trapezoid (242 ticks, 8° of lag on the 633-tap class). The taps are piecewise linear between
knots every ``step`` taps (a quarter of the unknowns; a finer grid gained nothing here). Each
iteration linearises the integrals at the current taps (``moves.swing``), bounds each |I| by a
regular octagon's support lines, and solves the LP (HiGHS) within a trust region that grows or
shrinks with how well the linear model predicted the true worst value.

``Swift`` widens the problem (``move_aware_swift``'s class: every move of 60°..180° settles,
180° in 5.4 s, robust to ±5 %; the 180°-only problem needs 6.3 s for the same):

* the acceleration margin becomes ``QUANTISED_A_MARGIN`` (0.99: the follower counts
  whole-step rounding as quantisation, ``fb::Follower``), twice what the whole-step margin
  leaves at 720°/s². It helps the band's edges a little; on half of a_max the class still
  meets its goals (``benchmarks/moves.py``);
* the worst is taken over several moves of the class (fractions of D), not D alone, and
  the nominal frequency's |I| counts ``nominal_weight`` times;
* the torsion's deflection during the move is bounded (|D·S_t h| ≤ ``twist_max_rad``, S_t the
  torsion modes' ``moves.deflection`` matrix): without it the 5.4 s class twists the belt by
  17° on the way (linear model); with 10° the twist left after 180° is 0.08°.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from flyingbelt.modes import ModalSet
from flyingbelt.moves.classes import raise_orders
from flyingbelt.moves.deflection import deflection_matrix
from flyingbelt.moves.swing import octagon_cuts, swing_integrals
from flyingbelt.shaping import Shaper
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.turns import swing_omegas

FACTORS = (0.95, 1.0, 1.05)
STEPS_PER_TICK_MARGIN = 1  # the rounded step count is off the smooth one by < 1 step
#: The fraction of a_max a smooth reference may use when the follower tracks its rounding as
#: quantisation: nearly all. The board's float32 FIR moves the smooth reference's second
#: difference by ~5e-4 steps, far above the follower's 1e-6 tolerance, so a class at exactly
#: a_max falls back on some start angles; at 0.99 it does not.
QUANTISED_A_MARGIN = 0.99


@dataclass(frozen=True)
class Swift:
    """The widened minimax problem (see the module's docstring). Fractions of the class's
    design move, the nominal frequency's weight, the torsion's deflection bound [rad]."""

    moves: tuple[float, ...] = (1 / 3, 1 / 2, 2 / 3, 5 / 6, 1.0)
    nominal_weight: float = 2.0
    twist_max_rad: float = 10 * math.pi / 180

    def __post_init__(self) -> None:
        if not self.moves or not all(0 < f <= 1 for f in self.moves):
            raise ValueError(f"move fractions must be in (0, 1], got {self.moves!r}")
        if not (self.nominal_weight > 0 and self.twist_max_rad > 0):
            raise ValueError("the nominal weight and the twist bound must be positive")


@dataclass(frozen=True)
class Limits:
    """The stage's limits [rad/s, rad/s²] and its resolution [steps/rev]."""

    v_max: float
    a_max: float
    steps_per_rev: int = 10_000

    def _per_tick(self, value: float, ts_s: float, power: int) -> float:
        return value * ts_s**power * self.steps_per_rev / (2 * math.pi)

    def v_margin(self, ts_s: float) -> float:
        """The fraction of v_max the smooth taps may ask for: a tick's whole steps are off the
        smooth count by < 1, so it may reach ⌊V⌋ − 1 of the V = v_max·Ts steps per tick."""
        v = self._per_tick(self.v_max, ts_s, 1)
        if v < 2:
            raise ValueError(f"v_max {self.v_max} rad/s is under two steps per tick")
        return (math.floor(v) - STEPS_PER_TICK_MARGIN) / v

    def a_margin(self, ts_s: float) -> float:
        """The fraction of a_max the smooth taps may ask for: the change of the whole-step
        count is off the smooth one by < 2 steps, so it may reach ⌊A⌋ − 1 of A = a_max·Ts²."""
        a = self._per_tick(self.a_max, ts_s, 2)
        if a < 2:
            raise ValueError(f"a_max {self.a_max} rad/s² is under two steps per tick²: the "
                             "follower's rounding alone would use it all")
        return (math.floor(a) - 1) / a


def hat_basis(n: int, step: int) -> np.ndarray:
    """n × m matrix of hat functions with knots every ``step`` taps from 0 to n − 1."""
    if step < 1 or (n - 1) % step:
        raise ValueError(f"n − 1 = {n - 1} taps must be a multiple of the knot step {step}")
    knots = np.arange(0, n, step)
    return np.clip(1.0 - np.abs(np.arange(n)[:, None] - knots[None, :]) / step, 0.0, None)


def worst_swing(taps: np.ndarray, ts_s: float, move_rad: float, omegas) -> float:
    """max |I±(move, ω)| over ``omegas``."""
    return max(abs(v) for w in omegas for v in swing_integrals(taps, ts_s, move_rad, w))


def _pairs(move_rad: float, omegas, factors, swift: Swift | None):
    """The (move, ω) pairs the worst is taken over, and each one's weight."""
    fractions = (1.0,) if swift is None else swift.moves
    pairs = [(f * move_rad, w) for f in fractions for w in omegas]
    nominal = 1.0 if swift is None else swift.nominal_weight
    weights = [nominal if fac == 1.0 else 1.0 for _ in fractions for fac in factors]
    return pairs, np.array(weights)


def _worst(taps: np.ndarray, ts_s: float, pairs, weights: np.ndarray) -> float:
    """max over the pairs of weight·|I±|."""
    return max(wt * max(abs(v) for v in swing_integrals(taps, ts_s, d, w))
               for (d, w), wt in zip(pairs, weights, strict=True))


def _swing_cuts(x: np.ndarray, basis: np.ndarray, ts_s: float, pairs, weights: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray]:
    """Rows [w·r, −1] and right-hand sides w·c of w·r·x' − t ≤ w·c for every pair, ± and
    octagon side."""
    rows, offsets = octagon_cuts(x, basis, ts_s, pairs)
    w = np.repeat(weights, rows.shape[0] // len(pairs))
    return np.hstack([rows * w[:, None], -np.ones((rows.shape[0], 1))]), offsets * w


def _twist_rows(modes: ModalSet, ts_s: float, n: int, move_rad: float, basis: np.ndarray,
                swing: str) -> np.ndarray:
    """D·S_t·basis: the torsion modes' deflection at each tap of a move of D."""
    torsion = ModalSet(tuple(m for m in modes if not m.name.startswith(swing)))
    return move_rad * deflection_matrix(torsion, ts_s, n, n * ts_s)[:n] @ basis


def design_minimax(modes: ModalSet, ts_s: float, n: int, move_rad: float, limits: Limits,
                   factors=FACTORS, step: int = 4, torsion_order: int = 2, iters: int = 200,
                   swing: str = "swing", progress=None, swift: Swift | None = None
                   ) -> tuple[Shaper, float]:
    """The n-tap class shaper for moves up to ``move_rad`` minimising the worst swing integral
    over swing frequencies ω_s·``factors`` (``swift``: the widened problem, see the module).
    Returns it and that worst |I±| (unweighted). Raises ``ValueError`` if the torsion's
    conditions cannot be met within the limits at n taps."""
    if not (math.isfinite(move_rad) and 0 < move_rad <= 2 * math.pi):
        raise ValueError(f"move_rad must be in (0, 2π], got {move_rad!r}")
    w_s = min(swing_omegas(modes, swing))
    pairs, weights = _pairs(move_rad, [w_s * f for f in factors], factors, swift)
    robust = raise_orders(modes, torsion_order, swing)
    others = ModalSet(tuple(m for m in robust if not m.name.startswith(swing)))
    basis = hat_basis(n, step)
    m = basis.shape[1]
    a_eq, b_eq = equality_system(others, n, ts_s)
    a_eq = a_eq @ basis
    x_max = limits.v_margin(ts_s) * limits.v_max * ts_s / move_rad
    a_margin = limits.a_margin(ts_s) if swift is None else QUANTISED_A_MARGIN
    dh = a_margin * limits.a_max * ts_s**2 / move_rad
    dx = np.full(m + 1, dh * step)
    dx[0] = dx[-1] = dh  # from and to zero: one tap
    diff = np.eye(m + 1, m) - np.eye(m + 1, m, -1)
    a_lim, b_lim = np.vstack([diff, -diff]), np.concatenate([dx, dx])
    if swift is not None:
        tw = _twist_rows(modes, ts_s, n, move_rad, basis, swing)
        a_lim = np.vstack([a_lim, tw, -tw])
        b_lim = np.concatenate([b_lim, np.full(2 * n, swift.twist_max_rad)])
    start = linprog(np.zeros(m), A_ub=a_lim, b_ub=b_lim, A_eq=a_eq, b_eq=b_eq,
                    bounds=(0, x_max), method="highs")
    if start.status != 0:
        raise ValueError(f"{n} taps cannot meet the torsion's conditions within the stage's "
                         "limits: allow more taps")
    x = start.x
    current, radius = _worst(basis @ x, ts_s, pairs, weights), x_max / 4
    cost = np.append(np.zeros(m), 1.0)
    a_lim_t = np.hstack([a_lim, np.zeros((a_lim.shape[0], 1))])
    a_eq_t = np.hstack([a_eq, np.zeros((a_eq.shape[0], 1))])
    for _ in range(iters):
        rows, rhs = _swing_cuts(x, basis, ts_s, pairs, weights)
        bounds = [(max(0.0, v - radius), min(x_max, v + radius)) for v in x] + [(0, None)]
        r = linprog(cost, A_ub=np.vstack([a_lim_t, rows]), b_ub=np.concatenate([b_lim, rhs]),
                    A_eq=a_eq_t, b_eq=b_eq, bounds=bounds, method="highs")
        if progress is not None:
            progress.update(1)
        if r.status != 0:
            radius /= 2
            continue
        trial = _worst(basis @ r.x[:m], ts_s, pairs, weights)
        if trial < current:
            ratio = (current - trial) / max(current - r.x[-1], 1e-15)
            x, current = r.x[:m], trial
            radius = min(2 * radius, x_max) if ratio > 0.75 else \
                (radius / 2 if ratio < 0.25 else radius)
        else:
            radius /= 2
        if radius < 1e-9 * x_max:
            break
    h = np.maximum(basis @ x, 0.0)
    h /= h.sum()
    worst = _worst(h, ts_s, pairs, np.ones(len(pairs)))
    shaper = Shaper(h, ts_s, robust, "minimax_class", None, None,
                    meta={"move_rad": move_rad, "factors": tuple(factors),
                          "limits": (limits.v_max, limits.a_max), "worst": worst,
                          "swift": swift})
    return shaper, worst
