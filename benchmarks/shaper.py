"""Full shaper design time (n_min search + H2 QP), ours vs a plain cvxpy formulation.

The paper's modes (2.58 and 3.55 rad/s, xi = 0.01), s_f = 0.15, at Ts = 10 ms and 1 ms; medians
of several runs, in one process, wall and CPU time. "cold": every run designs a modal set never
designed before (the paper's modes with both frequencies moved by a further 1e-4 relative each
run) and the caches are cleared too: no cache can hit (a new belt: rows, HiGHS model and all);
"warm": the same modes again (a slider moving s_f: the rows and the LP's last basis are reused,
the LP and QP are still solved and n_min proven). The cvxpy baseline solves the same
constraints (same rows from ``flyingbelt.shaping.conditions``) with cvxpy's default solvers:
one new problem per length in a bisection from the same lower bound, then the QP.

HiGHS takes one thread count per process, from its first model: ours run first and ask for one
thread, and cvxpy's HiGHS (its fallback) asks for one thread too, so both get what they ask.
Run: PYTHONPATH=$PWD .venv/bin/python benchmarks/shaper.py
"""

import math
import os
import statistics
import time
import warnings

import cvxpy as cp
import numpy as np

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import cache, design, paper_modes, smoothed_length
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.synthesis import lower_bound_taps

RUNS = 7  # cvxpy's designs (seconds each at 1 ms)
OUR_RUNS = 31  # ours (milliseconds each)
FALLBACKS = []  # solver failures of the default, retried with cvxpy's HiGHS interface
TARGETS = {0.01: 0.002, 0.001: 0.030}  # cold design time [s]
MIN_RATIO = 50


def solve(problem, fallback):
    try:
        problem.solve()
    except cp.error.SolverError:
        FALLBACKS.append(fallback)
        options = {"threads": 1} if fallback == cp.HIGHS else {}  # as ours (see the doc)
        problem.solve(solver=fallback, **options)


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


def timed(f, setup=lambda run: None, runs=RUNS):
    """(median wall time [s], median CPU time of this process [s], the first result) of
    ``runs`` calls of ``f``, ``setup(run)`` before each (not timed; it gives f its argument).
    On a shared machine the CPU time shows what the wall time would be without the other
    programs."""
    wall, cpu, out = [], [], None
    for run in range(runs):
        arg = setup(run)
        t0, c0 = time.perf_counter(), time.process_time()
        result = f(arg)
        out = result if out is None else out
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu), out


def new_modes(run: int) -> ModalSet:
    """A modal set no earlier run designed (run 0: the paper's modes); the caches cleared."""
    cache.clear()
    k = 1 + 1e-4 * run
    return ModalSet(tuple(Mode(m.omega * k, m.xi, m.name, m.band, m.order)
                          for m in paper_modes()))


def main() -> None:
    warnings.simplefilter("ignore")
    modes = paper_modes()
    design(paper_modes(0.02), 0.01, 0.15)  # warm up (HiGHS banner, numba, imports)
    print(f"load average before: {', '.join(f'{x:.1f}' for x in os.getloadavg())}")
    for ts, target in TARGETS.items():
        t_cold, c_cold, s = timed(lambda m, ts=ts: design(m, ts, 0.15), new_modes, OUR_RUNS)
        t_warm, c_warm, s_warm = timed(lambda _, ts=ts: design(modes, ts, 0.15), runs=OUR_RUNS)
        assert np.array_equal(s.taps, s_warm.taps) and s.n_min == s_warm.n_min
        FALLBACKS.clear()
        t_cvx, c_cvx, (n_min_cvx, h_cvx) = timed(lambda _, ts=ts: cvxpy_design(modes, ts, 0.15))
        diff = np.max(np.abs(h_cvx - s.taps)) if h_cvx.size == s.n else float("nan")
        ratio = t_cvx / t_cold
        verdict = "met" if t_cold <= target and ratio >= MIN_RATIO else "MISSED"
        print(f"Ts = {1e3 * ts:g} ms (n_min {s.n_min}, n {s.n}; cvxpy's n_min {n_min_cvx}, "
              f"max tap difference {diff:.1e}), medians of {OUR_RUNS} (ours) and {RUNS} "
              "(cvxpy), wall (CPU):")
        print(f"  cold {1e3 * t_cold:.2f} ms ({1e3 * c_cold:.2f}), warm {1e3 * t_warm:.2f} ms "
              f"({1e3 * c_warm:.2f}), cvxpy {1e3 * t_cvx:.0f} ms ({1e3 * c_cvx:.0f}); "
              f"cvxpy / cold {ratio:.0f}x ({c_cvx / c_cold:.0f}x), cvxpy / warm "
              f"{t_cvx / t_warm:.0f}x; target cold <= {1e3 * target:g} ms and >= "
              f"{MIN_RATIO}x: {verdict}")
        if FALLBACKS:
            print(f"  (cvxpy's default solver failed {len(FALLBACKS)} times in {RUNS} runs; "
                  f"retried with {sorted(set(FALLBACKS))})")
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    print(f"machine: {os.cpu_count()} cores, load average after {load} (1, 5, 15 min; wall >> "
          "CPU: other programs had the cores)")


if __name__ == "__main__":
    main()
