"""The paper's two shaper problems (Algorithm 1) written in cvxpy: the readable statement.

For taps h_0 … h_{n−1} at t_i = i·Ts and each mode (ω, ξ, robustness order r), with
σ = ξω + iω√(1 − ξ²) and F(σ) = Σ h_i e^{σ t_i} (the shaper's Laplace transform at the mode):

    Σ_i h_i τ_i^k e^{σ t_i} = 0   for k = 0 … r   (real and imaginary parts), τ_i = t_i / t_{n−1}
    Σ_i h_i = 1,   h ≥ 0

k = 0 is V = 0 (no vibration left); k = 1, 2 are F′(σ) = 0, F″(σ) = 0, i.e. V stays zero to
first and second order when ω or ξ is off (ZVD, ZVDD). τ only scales the rows.

* **LP, time-optimal**: the smallest n for which these constraints are feasible.
* **QP, H2 shaper-smoother**: on n = n_min + round(s_f·n_min) taps, minimise ‖h‖².

A new cvxpy problem per length, default solvers: slow, and meant to be read and to cross-check
``flyingbelt.shaping`` (which solves the same problems much faster), not to be used by it.
"""

from __future__ import annotations

import cvxpy as cp
import numpy as np

from flyingbelt.modes import ModalSet


def zero_vibration(h: cp.Variable, modes: ModalSet, ts_s: float) -> list[cp.Constraint]:
    """The constraints above on the taps ``h``, for every mode in ``modes``."""
    n = h.shape[0]
    t = np.arange(n) * ts_s
    tau = t / max(t[-1], ts_s)
    constraints = [cp.sum(h) == 1, h >= 0]
    for m in modes:
        sigma = complex(m.xi * m.omega, m.omega * np.sqrt(1.0 - m.xi**2))
        for k in range(m.order + 1):
            z = tau**k * np.exp(sigma * t)  # the k-th derivative of F in σ, scaled
            constraints += [z.real @ h == 0, z.imag @ h == 0]
    return constraints


def feasible_taps(modes: ModalSet, ts_s: float, n: int) -> np.ndarray | None:
    """The LP on ``n`` taps, or None when no n-tap shaper meets the modes. At n_min there can
    be more than one feasible h: this picks the one whose mass comes earliest (least Σ i·h_i)."""
    h = cp.Variable(n)
    problem = cp.Problem(cp.Minimize(np.arange(n) @ h), zero_vibration(h, modes, ts_s))
    # HiGHS's simplex: a clean feasible/infeasible verdict. One thread, as flyingbelt.shaping
    # asks: HiGHS refuses a second thread count in the same process.
    problem.solve(solver=cp.HIGHS, threads=1)
    return np.asarray(h.value) if problem.status == cp.OPTIMAL else None


def time_optimal(modes: ModalSet, ts_s: float, max_taps: int = 1 << 14
                 ) -> tuple[int, np.ndarray]:
    """(n_min, taps): the shortest feasible length, by doubling then bisection on the LP."""
    lo, hi = 0, 1  # lo infeasible (no taps), hi to be found feasible
    while (taps := feasible_taps(modes, ts_s, hi)) is None:
        if hi >= max_taps:
            raise ValueError(f"no shaper of up to {max_taps} taps meets these modes")
        lo, hi = hi, min(2 * hi, max_taps)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        found = feasible_taps(modes, ts_s, mid)
        lo, hi, taps = (lo, mid, found) if found is not None else (mid, hi, taps)
    return hi, taps


def h2_optimal(modes: ModalSet, ts_s: float, n: int) -> np.ndarray:
    """The QP on ``n`` taps: the feasible h of least ‖h‖²."""
    h = cp.Variable(n)
    problem = cp.Problem(cp.Minimize(cp.sum_squares(h)), zero_vibration(h, modes, ts_s))
    problem.solve()
    if problem.status != cp.OPTIMAL:
        raise ValueError(f"the H2 problem on {n} taps is {problem.status}")
    return np.asarray(h.value)
