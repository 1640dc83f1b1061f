"""The calm class: the gentlest large turn we found that still settles by the paper's 5.4 s.

The point-to-point goals (every move settles, 180° by 5.4 s, robust to ±5 %) are met by the
swift class, which cancels the swing a move leaves and turns hard on the way; the gentle class
turns softly but takes 7 s. Here the taps minimise the belt's deflection *during* the turn, as
the gentle class does, but what a move leaves is bounded directly on the same turn model
(``moves.turn_deflection``), after the class's end, instead of through the swing integrals:

    min Σ_j (D/D_j)²·‖y_j(h)‖² + w_peak·N·max_k |y_k(h)|²,

with y_j the α − ε2 of the large turns D_j (``energy_moves_rad``: 90°..180°), each counted
relative to its size, and y the largest one's (D), subject to

* every move of the class (``moves_rad``), at the belt's nominal frequencies: |y(t)| ≤
  ``settle_rad`` after the class's end (the largest move: ≤ ``settle_largest_rad``, so that
  180° leaves less than 1/100 of constant velocity's 49°);
* the largest move on belts whose frequencies are × ``factors`` (0.95 and 1.05): the same
  with ``settle_off_rad`` (0.47° and 0.38°), for the robustness goal, ≤ 1° pk-pk after 180°.
  The turn model misses the nonlinear model's tail by different amounts on the two sides
  (with 0.4° on both, 180° leaves 0.82° and 0.96° pk-pk): these leave 0.95° on both, and the
  looser bound at −5 % lowers the turn's peak from 4.0° to 3.4°;
* Σh = 1, h ≥ 0 and the stage's limits on the taps (the speed with its whole-step margin,
  ``accel_share``·``minimax.QUANTISED_A_MARGIN``·a_max: ``moves.gentle``).

The torsion needs no conditions of its own: its part of α − ε2 is in y. The tail is bounded on
every ``TAIL_STRIDE``-th tick of a 20 s window (14.6 s after a 541-tap class: six swing
periods). Two undamped modes can still line up later; the nonlinear model's runs check what is
left (``benchmarks/calm.py``, the tests). After the class's end the belt swings freely, so each
tail's linearisation has rank 2 per mode: the QP bounds it on those few coordinates, with sparse
rows instead of dense ones (in a 12 s window one QP took 0.7 s instead of 11 s). Solved like the
gentle class: each step linearises y (exact Jacobians) and solves the QP (Clarabel) within a
trust region (``trust_region``), the taps piecewise linear between knots every ``step`` taps;
the first step is linearised at h = 0 (the linear map).

What it shows (``benchmarks/calm.py``, README "Digital twin"): it meets the point-to-point
goals, and on the nonlinear model the mean square of α − ε2 during 90°, 150° and 180° turns is
0.77–0.85 of ``h2_turns``'s (the gentle class, 7 s: 0.68–0.72); a 180° turn peaks at 3.4°
(``h2_turns``: 4.2°). While the belt tracks visitors it meets the twin's goal against the
table's strategies in 22 of 30 scenes (the gentle class: 25), but the gentle class's α − ε2 rms
and twist are lower in nearly all.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flyingbelt.modes import ModalSet
from flyingbelt.moves.gentle import _pad, qp
from flyingbelt.moves.minimax import QUANTISED_A_MARGIN, Limits, hat_basis
from flyingbelt.moves.trust_region import descend
from flyingbelt.moves.turn_deflection import TurnDeflection
from flyingbelt.shaping import Shaper

PENALTY = 1e3  # merit per radian of the worst tail over its bound: feasibility first
WINDOW_S = 20.0  # the deflection and the tails are counted this long from the move's start
PEAK_STRIDE = 4  # the peak is bounded every 4th tick (40 ms ≪ the 1.7 s torsion period)
TAIL_STRIDE = 2  # the tails every 2nd


def _deg(*values: float) -> tuple[float, ...]:
    return tuple(math.radians(v) for v in values)


@dataclass(frozen=True)
class CalmSpec:
    """What the calm class asks for (see the module's doc); angles in radians."""

    n_taps: int = 541
    moves_rad: tuple[float, ...] = _deg(45, 60, 90, 120, 150, 180)
    settle_rad: float = math.radians(0.45)
    settle_largest_rad: float = math.radians(0.2)
    settle_off_rad: tuple[float, ...] = _deg(0.47, 0.38)  # one per factor
    factors: tuple[float, ...] = (0.95, 1.05)
    energy_moves_rad: tuple[float, ...] = _deg(90, 120, 150, 180)
    peak_weight: float = 0.1
    accel_share: float = 1.0
    step: int = 4
    iters: int = 60

    def __post_init__(self) -> None:
        if not (self.moves_rad and all(0 < d <= 2 * math.pi for d in self.moves_rad)):
            raise ValueError(f"moves must be in (0, 2π] rad, got {self.moves_rad}")
        bounds = (self.settle_rad, self.settle_largest_rad, *self.settle_off_rad)
        if not all(b > 0 for b in bounds):
            raise ValueError(f"the settle bounds must be > 0 rad, got {bounds}")
        if not (0 < self.accel_share <= 1 and self.n_taps >= 2 and self.peak_weight >= 0):
            raise ValueError(f"need accel_share in (0, 1], ≥ 2 taps and peak_weight ≥ 0, got "
                             f"{self.accel_share}, {self.n_taps}, {self.peak_weight}")
        if any(not f > 0 or f == 1.0 for f in self.factors):
            raise ValueError(f"factors must be > 0 and off 1, got {self.factors}")
        if len(self.settle_off_rad) != len(self.factors):
            raise ValueError(f"need one settle bound off the nominal belt per factor "
                             f"{self.factors}, got {self.settle_off_rad}")
        if not (self.energy_moves_rad and set(self.energy_moves_rad) <= set(self.moves_rad)):
            raise ValueError(f"the energy's moves {self.energy_moves_rad} must be some of the "
                             f"class's moves {self.moves_rad}")

    def energy_weight(self, move_rad: float, factor: float) -> float:
        """(D_max/D)² for the energy's moves on the nominal belt, else 0: each large turn's
        deflection counts relative to its size (it grows about as the move)."""
        if factor != 1.0 or move_rad not in self.energy_moves_rad:
            return 0.0
        return (max(self.moves_rad) / move_rad) ** 2

    def bounds(self) -> list[tuple[float, float, float]]:
        """(move [rad], frequency factor, bound on |α − ε2| after the class's end [rad])."""
        d_max = max(self.moves_rad)
        out = [(d, 1.0, self.settle_largest_rad if d == d_max else self.settle_rad)
               for d in self.moves_rad]
        return out + [(d_max, f, b)
                      for f, b in zip(self.factors, self.settle_off_rad, strict=True)]


class _Problem:
    """The SCP's fixed parts, in the knots x (taps h = B x), the peak p and the tails' slack s."""

    def __init__(self, modes: ModalSet, ts_s: float, spec: CalmSpec, limits: Limits,
                 weights) -> None:
        n, self.d_max = spec.n_taps, max(spec.moves_rad)
        if n * ts_s >= WINDOW_S:
            raise ValueError(f"{n} taps leave no tail in the {WINDOW_S} s window")
        self.n, self.spec, self.bounds = n, spec, spec.bounds()
        self.basis = hat_basis(n, spec.step)
        self.m = m = self.basis.shape[1]
        self.turns = {f: TurnDeflection(modes.scaled(f), ts_s, n, WINDOW_S, weights)
                      for f in {f for _, f, _ in self.bounds}}
        self.x_max = limits.v_margin(ts_s) * limits.v_max * ts_s / self.d_max
        dh = QUANTISED_A_MARGIN * spec.accel_share * limits.a_max * ts_s**2 / self.d_max
        dx = np.full(m + 1, dh * spec.step)
        dx[0] = dx[-1] = dh  # from and to rest: one tap
        diff = np.eye(m + 1, m) - np.eye(m + 1, m, -1)
        self.a_ub, self.b_ub = np.vstack([_pad(diff), _pad(-diff)]), np.concatenate([dx, dx])
        self.a_eq = _pad(self.basis.sum(axis=0)[None, :])
        self.b_eq = np.array([1.0])

    def responses(self, h: np.ndarray) -> list[tuple[float, float, float, np.ndarray]]:
        """(move, factor, bound, α − ε2 [rad] over the window) for each of the spec's bounds,
        for taps h."""
        return [(d, f, b, self.turns[f](h, d)) for d, f, b in self.bounds]

    def worst_tail(self, responses) -> float:
        """The largest |α − ε2| after the class's end as a share of its bound."""
        return max(float(np.max(np.abs(y[self.n:]))) / b for _, _, b, y in responses)

    def merit(self, x: np.ndarray) -> float:
        out = self.responses(self.basis @ x)
        y = next(y for d, f, _, y in out if f == 1.0 and d == self.d_max)
        energy = sum(self.spec.energy_weight(d, f) * float(r @ r) for d, f, _, r in out)
        over = max(float(np.max(np.abs(r[self.n:]))) - b for _, _, b, r in out)
        return float(energy + self.spec.peak_weight * y.size * np.max(np.abs(y)) ** 2
                     + PENALTY * max(0.0, over))

    def solve(self, x: np.ndarray | None, radius: float) -> np.ndarray | None:
        """One QP: without ``x`` the start (linearised at h = 0), else the step within
        ``radius``. Variables: the knots, p, s and each tail's coordinates z (below)."""
        m, n = self.m, self.n
        at = np.zeros(m) if x is None else x
        peak_rows, peak_rhs, tails = [], [], []
        quad, lin = self._objective()
        for d, f, bound in self.bounds:
            y, jac = self.turns[f].jacobian(self.basis @ at, d)
            jac = jac @ self.basis
            offset = y - jac @ at
            if w := self.spec.energy_weight(d, f):  # ‖y_j‖² linearised
                quad[:m, :m] += 2 * w * jac.T @ jac
                lin[:m] += 2 * w * jac.T @ offset
            if f == 1.0 and d == self.d_max:
                jp, op = jac[:n:PEAK_STRIDE], offset[:n:PEAK_STRIDE]
                ones = np.ones((jp.shape[0], 1))
                peak_rows += [_pad(jp, -ones), _pad(-jp, -ones)]
                peak_rhs += [-op, op]
            tails.append((_low_rank(jac[n:], offset[n:]), bound))
        k = sum(u.shape[1] for (u, _, _), _ in tails)
        rows = [_widen(self.a_ub, k), _widen(np.vstack(peak_rows), k)]
        rhs = [self.b_ub, np.concatenate(peak_rhs)]
        eq, eq_rhs, col = [_widen(self.a_eq, k)], [self.b_eq], m + 2
        for (u, c, c0), bound in tails:  # the tail y = U z, z = C x + c0: sparse rows on z
            r = u.shape[1]
            z_rows = np.zeros((u.shape[0], m + 2 + k))
            z_rows[:, col:col + r], z_rows[:, m + 1] = u, -1.0
            rows += [z_rows, -z_rows]
            rhs += [np.full(u.shape[0], bound)] * 2
            link = np.zeros((r, m + 2 + k))
            link[:, :m], link[:, col:col + r] = c, -np.eye(r)
            eq.append(link)
            eq_rhs.append(-c0)
            col += r
        lb = np.zeros(m) if x is None else np.maximum(0.0, x - radius)
        ub = np.full(m, self.x_max) if x is None else np.minimum(self.x_max, x + radius)
        eye = np.eye(m + 2, m + 2 + k)
        rows += [eye[:m], -eye[:m], -eye[m:]]  # lb ≤ x ≤ ub, p ≥ 0, s ≥ 0
        rhs += [ub, -lb, np.zeros(2)]
        quad = np.pad(quad, ((0, k), (0, k)))
        return qp(quad, np.pad(lin, (0, k)), np.vstack(eq), np.concatenate(eq_rhs),
                  np.vstack(rows), np.concatenate(rhs), m)

    def _objective(self):
        """The QP's P and q without the energies (``solve`` adds them): w·N·p² and the tails'
        slack at PENALTY."""
        m = self.m
        quad = np.zeros((m + 2, m + 2))
        quad[m, m] = 2 * self.spec.peak_weight * self.turns[1.0].n
        lin = np.zeros(m + 2)
        lin[m + 1] = PENALTY
        return quad, lin


def _low_rank(jac: np.ndarray, offset: np.ndarray, tol: float = 1e-10):
    """A tail's linearisation y ≈ J x + o as U (C x + c0): after the class's end the belt swings
    freely, so [J o] has rank ≤ 2 per mode (here 4). Its rows on U's few columns keep the
    QP sparse; the bound is kept on every ``TAIL_STRIDE``-th tick."""
    u, sv, vt = np.linalg.svd(np.column_stack([jac, offset])[::TAIL_STRIDE],
                              full_matrices=False)
    r = max(1, int(np.sum(sv > tol * sv[0])))
    zc = sv[:r, None] * vt[:r]
    return u[:, :r], zc[:, :-1], zc[:, -1]


def _widen(rows: np.ndarray, k: int) -> np.ndarray:
    """Rows on (x, p, s) widened by k zero columns for the tails' coordinates."""
    return np.hstack([rows, np.zeros((rows.shape[0], k))])


def design_calm(modes: ModalSet, ts_s: float, limits: Limits, spec: CalmSpec | None = None,
                weights=None, progress=None) -> tuple[Shaper, float]:
    """The calm class shaper and the worst |α − ε2| after its end over the spec's bounds, as a
    share of each bound (≤ 1: every bound holds on the turn model). ``weights``: the modes'
    participations in α − ε2 (``deflection.participations``; default: alike). Raises
    ``ValueError`` if the stage's limits cannot move the largest move in the spec's taps."""
    spec = CalmSpec() if spec is None else spec
    if spec.n_taps * limits.v_max * ts_s < max(spec.moves_rad):
        raise ValueError(f"{spec.n_taps} taps at {math.degrees(limits.v_max):g}°/s cannot "
                         f"move {math.degrees(max(spec.moves_rad)):g}°: allow more taps")
    p = _Problem(modes, ts_s, spec, limits, weights)
    x = p.solve(None, 0.0)
    if x is None:
        raise ValueError(f"{spec.n_taps} taps cannot meet the settle bounds and the stage's "
                         "limits even on the linear map: allow more taps or looser bounds")
    x = descend(p.solve, p.merit, x, p.x_max / 4, p.x_max, spec.iters, progress)
    h = np.maximum(p.basis @ x, 0.0)
    h /= h.sum()
    worst = p.worst_tail(p.responses(h))
    shaper = Shaper(h, ts_s, modes, "calm_class", None, None,
                    meta={"worst_tail": worst, "moves_rad": spec.moves_rad,
                          "limits": (limits.v_max, limits.a_max)})
    return shaper, float(worst)
