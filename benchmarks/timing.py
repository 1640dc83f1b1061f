"""The benchmarks' one timing helper: the median of several runs."""

import statistics
import time


def median_time(f, runs: int = 5):
    """(median wall time [s], the last result) of ``runs`` calls of ``f``."""
    times, out = [], None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out
