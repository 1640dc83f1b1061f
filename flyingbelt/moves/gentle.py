"""A class shaper for the artwork's real job: large turns while the belt tracks visitors.

The other classes minimise ‖h‖² (H2) or the worst swing; what the twin measures while the belt
follows people is mostly the deflection *during* a turn (the buckle lags a turning rotor by
≈ α̈/ω²), and how late the buckle gets there. Here the taps minimise that deflection y(h) for
the class's largest move D, its energy and its peak,

    min ‖y(h)‖² + w_peak·N·max_k |y_k(h)|²,

y from ``moves.turn_deflection`` (the swing about the rest point the turn drags along: the
linear ``moves.deflection`` misses the nonlinear model's 180° turn by up to 1.7°, this by 0.13°),

subject to

* the torsion's zero-vibration conditions (ZVD order) and Σh = 1;
* the swing of every move D_j of the class, for swing frequencies ω_s·f (f = 0.95, 1, 1.05):
  |I±(D_j, ω_s f)| ≤ ε (``moves.swing``; ε_nominal at f = 1 if given), and what of it reaches
  the buckle's angle, c_s·|I₊ − e^{2iD}·Ī₋| ≤ ``residual_rad`` at f = 1 (0.8° pk-pk of α − ε2
  by default, ``turn_deflection.swing_residual_pkpk``: every move of the class then settles
  within 0.5°; the swing is undamped, so what a move leaves lasts through the quiet spells
  between turns), the same at f ≠ 1 unless ``residual_off_rad`` is given (1.2° there makes
  the nominal belt's 180° turn 0.3° gentler at its peak, but the twin's goal was met in no
  more of the scenes that did not choose it: README, "Digital twin"). That bounds what one
  move from rest shows; the swing keeps its direction in the room while the rotor turns, so a
  later turn can show all of it, c_s·(|I₊| + |I₋|) (``turn_deflection.swing_size_pkpk``),
  which ``residual_any_orientation`` bounds instead (64 cuts per move and frequency, the design
  about 5× slower): the 180° turn is then far rougher, and the twin's scenes with it (README,
  "Digital twin");
* half the move done by ``half_s`` (Σ_{k < half_s/Ts} h_k ≥ ½): the buckle's lag behind its
  visitor is about when the turn is half done; and, if ``facing_s`` is given, the largest move
  within 5° of its end by then (Σ_{k < facing_s/Ts} h_k ≥ 1 − 5°/D_max: the twin's turn
  latency counts until the buckle faces a newcomer within 5°). Not the default: by 5.0 s
  instead of the default class's 5.34 s, it faces newcomers 0.15 s sooner on the twin's 60 s
  scene and turns rougher than ``h2_turns`` there (README, "Digital twin");
* the stage's limits on the taps: the speed with the whole-step margin (``minimax.Limits``);
  the acceleration ``accel_share``·``minimax.QUANTISED_A_MARGIN``·a_max (the margin: the
  follower counts the rounding to whole steps as quantisation). The share is
  1/(1 + D_min/D_max) = ¾ by default (D_min, D_max: the smallest and largest of ``moves_rad``),
  so that a move of D_min that starts while the largest still turns fits the stage's limits
  with it: the follower does not fall back to its trapezoid, whose full-acceleration jolt gave
  the sharpest spikes of α − ε2 in the twin's scenes.

Neither the deflection nor the swing integrals are linear in h: each iteration linearises both
at the current taps (the first at h = 0, where y is the linear map), bounds each |I| by a
regular octagon (|I| ≤ 1.08 ε) and solves the QP (Clarabel) within a trust region that grows
when the true merit fell and shrinks when it did not. The taps are piecewise linear
between knots every ``step`` taps (``minimax.hat_basis``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import clarabel
import numpy as np
from scipy import sparse

from flyingbelt.modes import ModalSet
from flyingbelt.moves.classes import raise_orders
from flyingbelt.moves.minimax import FACTORS, QUANTISED_A_MARGIN, Limits, hat_basis
from flyingbelt.moves.swing import (
    DIRECTIONS,
    across_cuts,
    across_value,
    amplitude_cuts,
    octagon_cuts,
    swing_integrals,
)
from flyingbelt.moves.trust_region import descend
from flyingbelt.moves.turn_deflection import TurnDeflection
from flyingbelt.shaping import Shaper
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.turns import swing_omegas

PENALTY = 1e3  # merit per unit of the worst |I|/ε above 1: feasibility first
WINDOW_S = 12.0  # the deflection is counted this long from the move's start
PEAK_STRIDE = 4  # the peak is bounded every 4th tick (40 ms ≪ the 1.7 s torsion period)
FACING_TOL_RAD = math.radians(5.0)  # "facing" a visitor, as the twin counts it


@dataclass(frozen=True)
class GentleSpec:
    """What the gentle class asks for (see the module's doc)."""

    n_taps: int = 701
    half_s: float = 2.7
    facing_s: float | None = None  # the largest move within FACING_TOL_RAD of its end by then
    eps: float = 0.07
    eps_nominal: float | None = None  # at f = 1 (default: eps)
    moves_rad: tuple[float, ...] = tuple(math.radians(d) for d in (60, 90, 120, 150, 180))
    factors: tuple[float, ...] = FACTORS
    peak_weight: float = 0.3
    step: int = 4
    iters: int = 60
    accel_share: float | None = None  # of a_max (default: 1/(1 + D_min/D_max))
    residual_rad: float | None = math.radians(0.8)  # α − ε2 pk-pk a move's swing leaves
    residual_off_rad: float | None = None  # the same off ω_s (default: residual_rad)
    residual_any_orientation: bool = False  # bound the swing's size, not what one move shows

    @property
    def facing_share(self) -> float:
        """The share of the largest move done by ``facing_s``: within FACING_TOL_RAD of its end."""
        return max(0.5, 1.0 - FACING_TOL_RAD / max(self.moves_rad))

    @property
    def share(self) -> float:
        """The share of the stage's acceleration the largest move may use."""
        if self.accel_share is not None:
            return self.accel_share
        return 1.0 / (1.0 + min(self.moves_rad) / max(self.moves_rad))

    def residual_at(self, factor: float) -> float | None:
        """The bound on what the swing leaves at swing frequency ω_s·factor [rad pk-pk]:
        ``residual_rad``, or ``residual_off_rad`` off the nominal frequency if it is given."""
        if self.residual_rad is None or factor == 1.0 or self.residual_off_rad is None:
            return self.residual_rad
        return self.residual_off_rad

    def eps_at(self, factor: float) -> float:
        """The bound on |I±| at swing frequency ω_s·factor."""
        return self.eps if factor != 1.0 or self.eps_nominal is None else self.eps_nominal

    def __post_init__(self) -> None:
        if not (self.moves_rad and all(0 < d <= 2 * math.pi for d in self.moves_rad)):
            raise ValueError(f"moves must be in (0, 2π] rad, got {self.moves_rad}")
        for name in ("residual_rad", "residual_off_rad"):
            value = getattr(self, name)
            if value is not None and not value > 0:
                raise ValueError(f"{name} must be > 0 or None, got {value}")
        if self.accel_share is not None and not 0 < self.accel_share <= 1:
            raise ValueError(f"accel_share must be in (0, 1], got {self.accel_share}")
        if self.facing_s is not None and not self.facing_s > self.half_s:
            raise ValueError(f"facing_s must be after half_s ({self.half_s} s) or None, got "
                             f"{self.facing_s}")
        if not (self.half_s > 0 and self.eps > 0 and self.n_taps >= 2
                and (self.eps_nominal is None or self.eps_nominal > 0)):
            raise ValueError(f"need half_s > 0, eps > 0, eps_nominal > 0 and ≥ 2 taps, got "
                             f"{self.half_s}, {self.eps}, {self.eps_nominal}, {self.n_taps}")


class _Problem:
    """The SCP's fixed parts for one spec, in the knots x (taps h = B x), the peak p and the
    slack s of the swing cuts: the deflection model and the linear constraints."""

    def __init__(self, modes: ModalSet, ts_s: float, spec: GentleSpec, limits: Limits,
                 weights, swing: str) -> None:
        n, self.d_max = spec.n_taps, max(spec.moves_rad)
        if max(spec.half_s, spec.facing_s or 0.0) >= n * ts_s:
            raise ValueError(f"half the move by {spec.half_s} s{_facing(spec)} needs more than "
                             f"{n} taps")
        self.ts, self.spec = ts_s, spec
        self.basis = hat_basis(n, spec.step)
        self.m = m = self.basis.shape[1]
        self.turn = TurnDeflection(modes, ts_s, n, WINDOW_S, weights, swing)
        w_s = min(swing_omegas(modes, swing))
        # (move, swing frequency, bound on |I±|, bound on what reaches the buckle)
        self.pairs = [(d, w_s * f, spec.eps_at(f), spec.residual_at(f))
                      for d in spec.moves_rad for f in spec.factors]
        torsion = ModalSet(tuple(md for md in raise_orders(modes, 1, swing)
                                 if not md.name.startswith(swing)))
        a_eq, self.b_eq = equality_system(torsion, n, ts_s)
        self.a_eq = _pad(a_eq @ self.basis)
        self.x_max = limits.v_margin(ts_s) * limits.v_max * ts_s / self.d_max
        dh = QUANTISED_A_MARGIN * spec.share * limits.a_max * ts_s**2 / self.d_max
        dx = np.full(m + 1, dh * spec.step)
        dx[0] = dx[-1] = dh  # from and to rest: one tap
        diff = np.eye(m + 1, m) - np.eye(m + 1, m, -1)
        done = [(spec.half_s, 0.5)]  # (by when [s], the share of the move done by then)
        if spec.facing_s is not None:
            done.append((spec.facing_s, spec.facing_share))
        sums = np.array([np.sum(self.basis[: round(t / ts_s)], axis=0) for t, _ in done])
        self.a_ub = np.vstack([_pad(diff), _pad(-diff), _pad(-sums)])  # |Δx|, share ≤ Σ
        self.b_ub = np.concatenate([dx, dx, [-share for _, share in done]])

    def deflection(self, x: np.ndarray) -> np.ndarray:
        """α − ε2 [rad] of the largest move through the taps B x."""
        return self.turn(self.basis @ x, self.d_max)

    def objective(self, x: np.ndarray):
        """The energy and peak linearised at x, y ≈ y(x) + J (x' − x): the QP's P and q, and
        the rows |y_k| ≤ p on every ``PEAK_STRIDE``-th tick."""
        m = self.m
        y, jac = self.turn.jacobian(self.basis @ x, self.d_max)
        jac = jac @ self.basis
        offset = y - jac @ x
        quad = np.zeros((m + 2, m + 2))
        quad[:m, :m] = 2 * jac.T @ jac
        quad[m, m] = 2 * self.spec.peak_weight * y.size
        lin = np.zeros(m + 2)
        lin[:m] = 2 * jac.T @ offset
        lin[m + 1] = PENALTY
        jp, op = jac[::PEAK_STRIDE], offset[::PEAK_STRIDE]
        ones = np.ones((jp.shape[0], 1))
        return quad, lin, np.vstack([_pad(jp, -ones), _pad(-jp, -ones)]), np.concatenate([-op, op])

    def worst(self, h: np.ndarray) -> float:
        """The largest swing figure over its bound, over the class's moves and frequencies for
        taps h: |I±| / ε and what of the swing can reach the buckle / its bound."""
        out = 0.0
        for d, w, e, bound in self.pairs:
            i_plus, i_minus = swing_integrals(h, self.ts, d, w)
            out = max(out, abs(i_plus) / e, abs(i_minus) / e)
            if bound is not None:
                out = max(out, self.turn.c_swing * self.residual(i_plus, i_minus, d) / bound)
        return out

    def residual(self, i_plus: complex, i_minus: complex, move_rad: float) -> float:
        """What the bound is on, per unit of c_s: what one move from rest shows,
        |I₊ − e^{2iD}·Ī₋|, or the swing's size |I₊| + |I₋|
        (``GentleSpec.residual_any_orientation``)."""
        if self.spec.residual_any_orientation:
            return abs(i_plus) + abs(i_minus)
        return abs(across_value(i_plus, i_minus, move_rad))

    def merit(self, x: np.ndarray) -> float:
        y = self.deflection(x)
        return float(y @ y + self.spec.peak_weight * y.size * np.max(np.abs(y)) ** 2
                     + PENALTY * max(0.0, self.worst(self.basis @ x) - 1.0))

    def cuts(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Re(ū·(I + ∇I·(x' − x))) ≤ ε + s for every move, frequency, ± and octagon side u;
        the same for c_s·A (``swing.across_cuts``), or c_s·(|I₊| + |I₋|) in any orientation
        (``swing.amplitude_cuts``), within ``GentleSpec.residual_at``."""
        pairs = [(d, w) for d, w, _, _ in self.pairs]
        rows, offsets = octagon_cuts(x, self.basis, self.ts, pairs)
        bounds = np.repeat([e for _, _, e, _ in self.pairs], 2 * len(DIRECTIONS))
        if self.spec.residual_rad is not None:
            cuts = amplitude_cuts if self.spec.residual_any_orientation else across_cuts
            a_rows, a_offsets = cuts(x, self.basis, self.ts, pairs)
            rows = np.vstack([rows, self.turn.c_swing * a_rows])
            offsets = np.concatenate([offsets, self.turn.c_swing * a_offsets])
            per_pair = a_rows.shape[0] // len(pairs)
            bounds = np.concatenate([bounds, np.repeat([r for *_, r in self.pairs], per_pair)])
        ones = np.ones((rows.shape[0], 1))
        return _pad(rows, s=-ones), bounds + offsets

    def solve(self, x: np.ndarray | None, radius: float) -> np.ndarray | None:
        """One QP: without ``x`` the start (linearised at h = 0, no swing cuts), else the step
        within ``radius``."""
        m = self.m
        quad, lin, peak_rows, peak_rhs = self.objective(np.zeros(m) if x is None else x)
        a_ub, b_ub = [self.a_ub, peak_rows], [self.b_ub, peak_rhs]
        if x is None:
            lb, ub = np.zeros(m), np.full(m, self.x_max)
        else:
            rows, rhs = self.cuts(x)
            a_ub.append(rows)
            b_ub.append(rhs)
            lb, ub = np.maximum(0.0, x - radius), np.minimum(self.x_max, x + radius)
        eye = np.eye(m + 2)
        a_ub += [eye[:m], -eye[:m], -eye[m:]]  # lb ≤ x ≤ ub, p ≥ 0, s ≥ 0
        b_ub += [ub, -lb, np.zeros(2)]
        return qp(quad, lin, self.a_eq, self.b_eq, np.vstack(a_ub), np.concatenate(b_ub), m)


def _facing(spec: GentleSpec) -> str:
    if spec.facing_s is None:
        return ""
    return f", within {math.degrees(FACING_TOL_RAD):g}° of its end by {spec.facing_s} s"


def _pad(rows: np.ndarray, p: np.ndarray | None = None, s: np.ndarray | None = None
         ) -> np.ndarray:
    """Rows on x widened by their columns for the peak p and the slack s (zero by default)."""
    zero = np.zeros((rows.shape[0], 1))
    return np.hstack([rows, zero if p is None else p, zero if s is None else s])


def qp(quad: np.ndarray, lin: np.ndarray, a_eq: np.ndarray, b_eq: np.ndarray,
       a_ub: np.ndarray, b_ub: np.ndarray, m: int) -> np.ndarray | None:
    """min ½vᵀPv + qᵀv s.t. A_eq v = b_eq, A_ub v ≤ b_ub, by Clarabel (interior point; DAQP,
    the active-set solver of the other designs, calls the starting problem infeasible, which
    cvxpy and Clarabel both solve); v[:m], or None if it did not solve."""
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    a = sparse.csc_matrix(np.vstack([a_eq, a_ub]))
    cones = [clarabel.ZeroConeT(b_eq.size), clarabel.NonnegativeConeT(b_ub.size)]
    sol = clarabel.DefaultSolver(sparse.csc_matrix(np.triu(quad)), lin, a,
                                 np.concatenate([b_eq, b_ub]), cones, settings).solve()
    if str(sol.status) not in ("Solved", "AlmostSolved"):
        return None
    return np.asarray(sol.x)[:m]


def design_gentle(modes: ModalSet, ts_s: float, limits: Limits, spec: GentleSpec | None = None,
                  weights=None, swing: str = "swing", progress=None) -> tuple[Shaper, float]:
    """The gentle class shaper and its worst |I±| over the spec's moves and frequencies.
    ``weights``: the modes' participations in α − ε2 (``deflection.participations``; default:
    alike). Raises ``ValueError`` if the torsion's conditions, the half-way time (and the
    facing time) and the stage's limits cannot all hold at the spec's length."""
    spec = GentleSpec() if spec is None else spec
    p = _Problem(modes, ts_s, spec, limits, weights, swing)
    x = p.solve(None, 0.0)
    if x is None:
        raise ValueError(f"{spec.n_taps} taps cannot meet the torsion's conditions, half the "
                         f"move by {spec.half_s} s{_facing(spec)} and the stage's limits: allow "
                         "more taps or a later half-way (or facing) time")
    x = descend(p.solve, p.merit, x, p.x_max / 4, p.x_max, spec.iters, progress)
    h = np.maximum(p.basis @ x, 0.0)
    h /= h.sum()
    worst = max(abs(v) for d, w, _, _ in p.pairs for v in swing_integrals(h, ts_s, d, w))
    shaper = Shaper(h, ts_s, modes, "gentle_class", None, None,
                    meta={"half_s": spec.half_s, "eps": spec.eps, "worst": worst,
                          "moves_rad": spec.moves_rad, "limits": (limits.v_max, limits.a_max)})
    return shaper, worst
