"""Full shaper design time (n_min search + H2 QP), ours vs a plain cvxpy formulation.

The paper's modes (2.58 and 3.55 rad/s, xi = 0.01), s_f = 0.15, at Ts = 10 ms and 1 ms; median
of 7 runs each, in one process, wall and CPU time. "cold": the design caches are cleared
before every run (a new belt: matrices, HiGHS model and all); "warm": the same modes again
(a slider moving s_f: the matrices and the LP's last basis are reused, the LP and QP are still
solved and n_min proven). The cvxpy baseline solves the same constraints (same rows from
``flyingbelt.shaping.conditions``) with cvxpy's default solvers: one new problem per length in
a bisection from the same lower bound, then the QP.
Run: .venv/bin/python benchmarks/shaper.py
"""

import math
import os
import statistics
import time
import warnings

import cvxpy as cp
import numpy as np

from flyingbelt.shaping import cache, design, paper_modes, smoothed_length
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.synthesis import lower_bound_taps

RUNS = 7
FALLBACKS = []  # solver failures of the default, retried with cvxpy's HiGHS interface
TARGETS = {0.01: 0.002, 0.001: 0.030}  # cold design time [s]
MIN_RATIO = 50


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


def timed(f, setup=lambda: None):
    """(median wall time [s], median CPU time of this process [s], the last result) of RUNS
    calls of ``f``, ``setup`` before each (not timed). On a shared machine the CPU time shows
    what the wall time would be without the other programs."""
    wall, cpu, out = [], [], None
    for _ in range(RUNS):
        setup()
        t0, c0 = time.perf_counter(), time.process_time()
        out = f()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu), out


def main() -> None:
    warnings.simplefilter("ignore")
    modes = paper_modes()
    design(modes, 0.01, 0.15)  # warm up (HiGHS banner, numba, imports)
    for ts, target in TARGETS.items():
        t_cold, c_cold, s = timed(lambda ts=ts: design(modes, ts, 0.15), cache.clear)
        t_warm, c_warm, s_warm = timed(lambda ts=ts: design(modes, ts, 0.15))
        assert np.array_equal(s.taps, s_warm.taps) and s.n_min == s_warm.n_min
        FALLBACKS.clear()
        t_cvx, c_cvx, (n_min_cvx, h_cvx) = timed(lambda ts=ts: cvxpy_design(modes, ts, 0.15))
        diff = np.max(np.abs(h_cvx - s.taps)) if h_cvx.size == s.n else float("nan")
        ratio = t_cvx / t_cold
        verdict = "met" if t_cold <= target and ratio >= MIN_RATIO else "MISSED"
        print(f"Ts = {1e3 * ts:g} ms (n_min {s.n_min}, n {s.n}; cvxpy's n_min {n_min_cvx}, "
              f"max tap difference {diff:.1e}), median of {RUNS}, wall (CPU):")
        print(f"  cold {1e3 * t_cold:.2f} ms ({1e3 * c_cold:.2f}), warm {1e3 * t_warm:.2f} ms "
              f"({1e3 * c_warm:.2f}), cvxpy {1e3 * t_cvx:.0f} ms ({1e3 * c_cvx:.0f}); "
              f"cvxpy / cold {ratio:.0f}x ({c_cvx / c_cold:.0f}x), cvxpy / warm "
              f"{t_cvx / t_warm:.0f}x; target cold <= {1e3 * target:g} ms and >= "
              f"{MIN_RATIO}x: {verdict}")
        if FALLBACKS:
            print(f"  (cvxpy's default solver failed {len(FALLBACKS)} times in {RUNS} runs; "
                  f"retried with {sorted(set(FALLBACKS))})")
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"machine: {os.cpu_count()} cores, load average {load} (wall >> CPU: other programs "
          "had the cores)")


if __name__ == "__main__":
    main()
