"""Shaper synthesis on a fixed Ts grid (paper §V, Algorithm 1).

1. The time-optimal length n_min: the smallest n for which {h ≥ 0, A_eq h = b_eq} is feasible.
   A provable lower bound (a nonnegative shaper that zeroes a mode to order r lasts at least
   (r + 1) half damped periods), an exponential bracket and a bisection, all on **one** HiGHS
   model whose taps beyond n are fixed to zero by their bounds (feasibility is monotone in n:
   a feasible shaper padded with a zero stays feasible). Our tests also check n_min − 1.
2. The H2-optimal shaper-smoother: n = n_min + round(s_f·n_min), min hᵀh under the same
   constraints. The problem has only a handful of equality rows m, so we solve its dual exactly:
   h(μ) = max(0, A_eqᵀμ) and A_eq h(μ) = b_eq, a piecewise-linear system in m unknowns, by a
   semismooth Newton method with a line search on the concave dual (each step an m × m solve).
   DAQP solves the primal QP as the fallback and as the cross-check in the tests.
"""

from __future__ import annotations

import contextlib
import math
import os
import warnings

import daqp
import highspy
import numpy as np

from flyingbelt.modes import ModalSet
from flyingbelt.shaping.conditions import equality_system

#: The longest shaper we design [taps]; beyond it the design fails naming the limit.
MAX_DESIGN_TAPS = 20000
FEASIBILITY_TOL = 1e-9  # on the unit-norm constraint rows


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


@contextlib.contextmanager
def _quiet_stdout():
    """HiGHS prints its banner from C on the first ``Highs()`` of a process, whatever the
    options; it would corrupt ``--json`` output, so fd 1 is muted around the construction."""
    import sys

    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


class FeasibilityLP:
    """One HiGHS model for all lengths up to ``n_cols``: min Σ i·h_i (earliest mass, a
    deterministic vertex) s.t. A h = b, h ≥ 0, taps i ≥ n fixed to zero."""

    def __init__(self, modes: ModalSet, ts_s: float, n_cols: int) -> None:
        self.A, self.b = equality_system(modes, n_cols, ts_s)
        self.n_cols = n_cols
        with _quiet_stdout():
            self.h = highspy.Highs()
        for k, v in (("output_flag", False), ("primal_feasibility_tolerance", 1e-10),
                     ("dual_feasibility_tolerance", 1e-10), ("threads", 1)):
            self.h.setOptionValue(k, v)
        lp = highspy.HighsLp()
        m = self.A.shape[0]
        lp.num_col_, lp.num_row_ = n_cols, m
        lp.col_cost_ = np.zeros(n_cols)
        lp.col_lower_ = np.zeros(n_cols)
        lp.col_upper_ = np.full(n_cols, highspy.kHighsInf)
        lp.row_lower_ = self.b
        lp.row_upper_ = self.b
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.start_ = np.arange(0, m * n_cols + 1, m, dtype=np.int32)
        lp.a_matrix_.index_ = np.tile(np.arange(m, dtype=np.int32), n_cols)
        lp.a_matrix_.value_ = self.A.T.ravel()
        self.h.passModel(lp)
        self.h.setOptionValue("presolve", "off")  # warm starts between lengths are the speed
        self.n = n_cols

    def set_length(self, n: int) -> None:
        lo, hi = sorted((self.n, n))
        if lo == hi:
            return
        idx = np.arange(lo, hi, dtype=np.int32)
        upper = np.zeros(len(idx)) if n < self.n else np.full(len(idx), highspy.kHighsInf)
        self.h.changeColsBounds(len(idx), idx, np.zeros(len(idx)), upper)
        self.n = n

    def solve(self, n: int) -> np.ndarray | None:
        """The polished vertex for length n, or None if infeasible."""
        self.set_length(n)
        self.h.run()
        if self.h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return None
        h = np.asarray(self.h.getSolution().col_value)[:n]
        return polish(self.A[:, :n], self.b, h)


def polish(A: np.ndarray, b: np.ndarray, h: np.ndarray) -> np.ndarray | None:
    """Re-solve the equalities exactly on the solver's support; None if that breaks h ≥ 0 or
    the residual stays above tolerance (a solver-tolerance 'feasible' that is not)."""
    support = np.flatnonzero(h > 1e-12 * max(1.0, np.max(h)))
    if support.size == 0:
        return None
    sol, *_ = np.linalg.lstsq(A[:, support], b, rcond=None)
    out = np.zeros_like(h)
    out[support] = sol
    if np.min(out) < -1e-12 or np.max(np.abs(A @ out - b)) > FEASIBILITY_TOL:
        out = np.maximum(h, 0.0)  # keep the solver's point if the re-solve is worse
        if np.max(np.abs(A @ out - b)) > 1e2 * FEASIBILITY_TOL:
            return None
    return np.maximum(out, 0.0)


def _search(lp: FeasibilityLP, lo: int, hi: int, best: np.ndarray) -> tuple[int, np.ndarray]:
    """Bisection between ``lo`` (infeasible) and ``hi`` (feasible, taps ``best``)."""
    while hi - lo > 1:
        mid = (lo + hi) // 2
        h = lp.solve(mid)
        if h is None:
            lo = mid
        else:
            hi, best = mid, h
    return hi, best


def _bracket_up(modes: ModalSet, ts_s: float, n: int, max_taps: int):
    """From a length ``n`` known to be infeasible or a lower bound, grow ×1.25 until feasible:
    (last infeasible, first feasible, its taps, the LP model)."""
    lp = FeasibilityLP(modes, ts_s, min(max_taps, 2 * n + 8))
    lo = n - 1
    while True:
        if n > lp.n_cols:
            lp = FeasibilityLP(modes, ts_s, min(max_taps, 2 * lp.n_cols))
        h = lp.solve(n)
        if h is not None:
            return lo, n, h, lp
        if n >= max_taps:
            raise InfeasibleShaperError(
                f"no nonnegative shaper of at most max_taps = {max_taps} taps "
                f"({max_taps * ts_s:.4g} s) meets the conditions")
        lo, n = n, min(max_taps, max(n + 1, math.ceil(1.25 * n)))


#: Above this many taps, n_min is first found on a coarser grid (a multiple of Ts).
COARSE_TAPS = 600


def time_optimal(modes: ModalSet, ts_s: float, max_taps: int = MAX_DESIGN_TAPS
                 ) -> tuple[int, np.ndarray, FeasibilityLP]:
    """(n_min, the time-optimal taps, the LP model) — see the module docstring.

    On a fine grid, n_min is first found on the grid k·Ts: a coarse shaper of n_c taps is a
    fine one of k(n_c − 1) + 1 taps (every k-th tap), so that length is feasible; the search
    then brackets downwards from it and bisects, with one fine model.
    """
    check_design_inputs(modes, ts_s)
    lb = lower_bound_taps(modes, ts_s)
    if lb > max_taps:
        raise InfeasibleShaperError(
            f"the shaper needs at least {lb} taps, above the limit max_taps = {max_taps}")
    k = max(1, lb // (COARSE_TAPS // 2))
    if k == 1:
        lo, hi, best, lp = _bracket_up(modes, ts_s, lb, max_taps)
    else:
        n_c, _, _ = time_optimal(modes, k * ts_s, max_taps)
        hi = k * (n_c - 1) + 1
        if hi > max_taps:
            raise InfeasibleShaperError(f"the shaper needs about {hi} taps, above the limit "
                                        f"max_taps = {max_taps}")
        lp = FeasibilityLP(modes, ts_s, hi)
        best = lp.solve(hi)
        step, lo = 2, None
        while lo is None:  # exponential bracket downwards
            n = max(lb - 1, hi - step)
            h = lp.solve(n) if n >= lb else None
            if h is None:
                lo = n
            else:
                hi, best, step = n, h, 2 * step
    hi, best = _search(lp, lo, hi, best)
    if hi == lb and lb > 2 and lp.solve(lb - 1) is not None:  # the bound is proven, but check
        warnings.warn(ShaperWarning("the lower bound on n was not tight; searching down"),
                      stacklevel=2)
        while hi > 2 and (h := lp.solve(hi - 1)) is not None:
            hi, best = hi - 1, h
    return hi, best, lp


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
    x, _, flag, _ = daqp.solve(np.eye(n), np.zeros(n), np.ascontiguousarray(A), bu, bl, sense,
                               primal_tol=1e-12)
    return np.maximum(np.asarray(x), 0.0) if flag > 0 else None


def h2_optimal(modes: ModalSet, ts_s: float, n: int, method: str = "dual") -> np.ndarray:
    """The H2-optimal n-tap shaper; raises if its constraints do not hold after solving."""
    A, b = equality_system(modes, n, ts_s)
    h = None
    if method == "dual":
        h = h2_dual_newton(A, b)
        if h is None:
            warnings.warn(ShaperWarning("dual Newton did not converge; solving with DAQP"),
                          stacklevel=2)
    if h is None:
        h = h2_daqp(A, b)
    if h is None or np.max(np.abs(A @ h - b)) > FEASIBILITY_TOL:
        raise InfeasibleShaperError(f"the H2 problem at n = {n} taps has no solution that "
                                    f"meets the constraints to {FEASIBILITY_TOL}")
    return h
