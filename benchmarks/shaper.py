"""Full shaper design time (n_min search + H2 QP), ours vs a plain cvxpy formulation.

The paper's modes (2.58 and 3.55 rad/s, xi = 0.01), s_f = 0.15, at Ts = 10 ms and 1 ms; median
of 5 runs each, in one process. The cvxpy baseline solves the same constraints (same rows from
``flyingbelt.shaping.conditions``) with cvxpy's default solvers: one new problem per length in
a bisection from the same lower bound, then the QP.
Run: .venv/bin/python benchmarks/shaper.py
"""

import math
import warnings

import cvxpy as cp
import numpy as np
from timing import median_time

from flyingbelt.shaping import design, paper_modes, smoothed_length
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.synthesis import lower_bound_taps

FALLBACKS = []  # solver failures of the default, retried with cvxpy's HiGHS interface


def solve(problem, fallback):
    try:
        problem.solve()
    except cp.error.SolverError:
        FALLBACKS.append(fallback)
        problem.solve(solver=fallback)


def cvxpy_design(modes, ts, s_f):
    def feasible(n):
        A, b = equality_system(modes, n, ts)
        h = cp.Variable(n)
        p = cp.Problem(cp.Minimize(0), [A @ h == b, h >= 0])
        solve(p, cp.HIGHS)
        return p.status == cp.OPTIMAL

    lo = lower_bound_taps(modes, ts) - 1
    hi = lo + 1
    while not feasible(hi):
        lo, hi = hi, math.ceil(1.25 * hi)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    n = smoothed_length(hi, s_f)
    A, b = equality_system(modes, n, ts)
    h = cp.Variable(n)
    solve(cp.Problem(cp.Minimize(cp.sum_squares(h)), [A @ h == b, h >= 0]), cp.OSQP)
    return hi, np.asarray(h.value)


def main() -> None:
    warnings.simplefilter("ignore")
    modes = paper_modes()
    design(modes, 0.01, 0.15)  # warm up (HiGHS banner, numba)
    for ts, target in ((0.01, 0.010), (0.001, 0.100)):
        t_ours, s = median_time(lambda ts=ts: design(modes, ts, 0.15))
        FALLBACKS.clear()
        t_cvx, (n_min_cvx, h_cvx) = median_time(lambda ts=ts: cvxpy_design(modes, ts, 0.15))
        diff = np.max(np.abs(h_cvx - s.taps)) if h_cvx.size == s.n else float("nan")
        print(f"Ts = {1e3 * ts:g} ms: ours {1e3 * t_ours:.1f} ms (n_min {s.n_min}, n {s.n}), "
              f"cvxpy {1e3 * t_cvx:.0f} ms (n_min {n_min_cvx}); ratio {t_cvx / t_ours:.0f}x; "
              f"max tap difference {diff:.1e}; target <= {1e3 * target:g} ms")
        if FALLBACKS:
            print(f"  (cvxpy's default solver failed {len(FALLBACKS)} times in 5 runs; "
                  f"retried with {sorted(set(FALLBACKS))})")


if __name__ == "__main__":
    main()
