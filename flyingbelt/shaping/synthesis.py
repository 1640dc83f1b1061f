"""Shaper synthesis on a fixed Ts grid (paper §V, Algorithm 1).

1. The time-optimal length n_min: the smallest n for which {h ≥ 0, A_eq h = b_eq} is feasible.
   The earliest-mass vertex (min Σ i·h_i) over a length that is usually feasible, by column
   generation on **one** HiGHS model from a coarse subgrid (``flyingbelt.shaping.lp``), ends at
   n_min; the LP at one tap fewer is then found infeasible (the proof: a Farkas certificate
   read off the vertex's basis, or else HiGHS's Farkas ray, checked on all columns;
   feasibility is monotone in n: a feasible shaper padded with a zero stays feasible). A
   provable lower bound (a nonnegative shaper that zeroes a mode to order r lasts at least
   (r + 1) half damped periods) is checked against the result. Our tests also check n_min − 1
   independently.
2. The H2-optimal shaper-smoother: n = n_min + round(s_f·n_min), min hᵀh under the same
   constraints. The problem has only a handful of equality rows m, so we solve its dual exactly:
   h(μ) = max(0, A_eqᵀμ) and A_eq h(μ) = b_eq, a piecewise-linear system in m unknowns, by a
   semismooth Newton method with a line search on the concave dual (each step an m × m solve).
   DAQP solves the primal QP as the fallback and as the cross-check in the tests.
"""

from __future__ import annotations

import math
import warnings

import daqp
import numpy as np

from flyingbelt.modes import ModalSet
from flyingbelt.shaping import cache
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.lp import FEASIBILITY_TOL, ColumnLP, shortest
from flyingbelt.shaping.threads import one_blas_thread

#: The longest shaper we design [taps]; beyond it the design fails naming the limit.
MAX_DESIGN_TAPS = 20000


class ShaperWarning(UserWarning):
    """A design step fell back to a less exact method; the result is still checked."""


class InfeasibleShaperError(ValueError):
    """No nonnegative shaper of at most the allowed length meets the conditions."""


def check_design_inputs(modes: ModalSet, ts_s: float) -> None:
    if not (isinstance(ts_s, (int, float)) and math.isfinite(ts_s) and ts_s > 0):
        raise ValueError(f"Ts must be a finite number > 0 s, got {ts_s!r}")
    shortest = min(2 * math.pi / m.omega for m in modes)
    if ts_s >= shortest / 2:
        raise ValueError(f"Ts = {ts_s} s must be below half the shortest period "
                         f"({shortest / 2:.4g} s, omega = {max(m.omega for m in modes):.4g} rad/s)")


def lower_bound_taps(modes: ModalSet, ts_s: float) -> int:
    """n ≥ 1 + ⌈max_k (r_k + 1) π / (ω_d,k Ts)⌉ − 1 for nonnegative taps (see the module doc)."""
    need = max((m.order + 1) * math.pi / (m.omega * math.sqrt(1 - m.xi**2)) for m in modes)
    return max(2, math.ceil(need / ts_s - 1e-9) + 1)


def upper_estimate_taps(modes: ModalSet, ts_s: float) -> int:
    """A length that is usually feasible: the convolution of the modes' own time-optimal
    shapers lasts Σ_k (r_k + 1) π / ω_d,k (plus a margin for the grid). Only a starting point:
    the search grows it if it is not."""
    need = sum((m.order + 1) * math.pi / (m.omega * math.sqrt(1 - m.xi**2)) for m in modes)
    return math.ceil(1.05 * need / ts_s) + 8


class FeasibilityLP(ColumnLP):
    """Feasibility of {A h = b, h ≥ 0} for every length up to ``n_cols`` on one HiGHS model
    (no objective): the independent check of n_min in the tests."""

    def __init__(self, modes: ModalSet, ts_s: float, n_cols: int) -> None:
        super().__init__(*equality_system(modes, n_cols, ts_s))

    def solve(self, n: int) -> np.ndarray | None:
        """The polished vertex for length n, or None if infeasible."""
        self.free(np.arange(self.n_cols) < n)
        h = self.run()
        return None if h is None else h[:n]


def time_optimal(modes: ModalSet, ts_s: float, max_taps: int = MAX_DESIGN_TAPS
                 ) -> tuple[int, np.ndarray]:
    """(n_min, the time-optimal taps) — see the module docstring.

    The time-optimal taps are the earliest-mass vertex (min Σ i·h_i) of length n_min."""
    check_design_inputs(modes, ts_s)
    lb = lower_bound_taps(modes, ts_s)
    if lb > max_taps:
        raise InfeasibleShaperError(
            f"the shaper needs at least {lb} taps, above the limit max_taps = {max_taps}")
    n_cols = min(max_taps, max(lb, upper_estimate_taps(modes, ts_s)))
    with one_blas_thread(), cache.LP_LOCK:
        while True:
            found = shortest(cache.n_min_lp(modes, ts_s, n_cols))
            if found is not None:
                break
            if n_cols >= max_taps:
                raise InfeasibleShaperError(
                    f"no nonnegative shaper of at most max_taps = {max_taps} taps "
                    f"({max_taps * ts_s:.4g} s) meets the conditions")
            n_cols = min(max_taps, math.ceil(1.5 * n_cols))
    n, taps = found
    if n < lb:
        warnings.warn(ShaperWarning("the lower bound on n was not tight"), stacklevel=2)
    return n, taps


def h2_dual_newton(A: np.ndarray, b: np.ndarray, tol: float = 1e-12, max_iter: int = 200
                   ) -> np.ndarray | None:
    """min ½‖h‖² s.t. A h = b, h ≥ 0 via its dual; None if Newton does not converge."""
    m = A.shape[0]
    mu = np.linalg.solve(A @ A.T, b)

    def dual(mu):
        h = np.maximum(A.T @ mu, 0.0)
        return b @ mu - 0.5 * h @ h, h

    phi, h = dual(mu)
    for _ in range(max_iter):
        g = b - A @ h
        if np.max(np.abs(g)) <= tol:
            return h
        S = (A.T @ mu) > 0
        H = A[:, S] @ A[:, S].T
        H += 1e-14 * max(1.0, np.trace(H)) * np.eye(m)
        try:
            d = np.linalg.solve(H, g)
        except np.linalg.LinAlgError:
            return None
        step = 1.0
        while step > 1e-12:
            phi_new, h_new = dual(mu + step * d)
            # Armijo on the dual, or (near the solution, where φ is flat to rounding) a halved
            # residual
            if phi_new >= phi + 1e-4 * step * (g @ d) or \
                    np.max(np.abs(b - A @ h_new)) < 0.5 * np.max(np.abs(g)):
                break
            step *= 0.5
        else:
            return None
        mu, phi, h = mu + step * d, phi_new, h_new
    return None


def h2_daqp(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """The same QP with DAQP (dense, primal)."""
    m, n = A.shape
    bu = np.concatenate([np.full(n, 1e30), b])
    bl = np.concatenate([np.zeros(n), b])
    sense = np.concatenate([np.zeros(n), np.full(m, 5)]).astype(np.int32)
    x, _, flag, _ = daqp.solve(np.eye(n), np.zeros(n), np.array(A, order="C"), bu, bl, sense,
                               primal_tol=1e-12)
    return np.maximum(np.asarray(x), 0.0) if flag > 0 else None


def h2_optimal(modes: ModalSet, ts_s: float, n: int, method: str = "dual") -> np.ndarray:
    """The H2-optimal n-tap shaper; raises if its constraints do not hold after solving."""
    with one_blas_thread():
        return _h2_optimal(modes, ts_s, n, method)


def _h2_optimal(modes: ModalSet, ts_s: float, n: int, method: str) -> np.ndarray:
    A, b = cache.equality(modes, n, ts_s)
    h = None
    if method == "dual":
        h = h2_dual_newton(A, b)
        if h is None:
            warnings.warn(ShaperWarning("dual Newton did not converge; solving with DAQP"),
                          stacklevel=3)
    if h is None:
        h = h2_daqp(A, b)
    if h is None or np.max(np.abs(A @ h - b)) > FEASIBILITY_TOL:
        raise InfeasibleShaperError(f"the H2 problem at n = {n} taps has no solution that "
                                    f"meets the constraints to {FEASIBILITY_TOL}")
    return h
