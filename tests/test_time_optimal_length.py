"""n_min, the time-optimal length, against a brute-force oracle: scan n upward one at a time,
each length checked by scipy's LP on condition rows written here from the definition of V
(``oracles``), not by the package's HiGHS model or condition rows.

The cases have a loose lower bound (n_min well above it), so the package's bracket and
bisection really run; a search that stops a step early, or a bracket that skips a length,
gives a different n."""

import warnings

import numpy as np
import pytest
from oracles import brute_force_n_min, feasible, residual_vibration

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import design_time_optimal
from flyingbelt.shaping.synthesis import lower_bound_taps


def _cases(seed: int, count: int, ts_s: float):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        k = int(rng.integers(2, 4))
        omegas = np.sort(rng.uniform(1.5, 8.0, k))
        if np.any(np.diff(omegas) < 0.1 * omegas[:-1]):
            continue
        out.append(tuple((float(w), float(rng.uniform(0.0, 0.08)), int(rng.integers(0, 3)))
                         for w in omegas))
    return [(ts_s, c) for c in out]


CASES = _cases(0, 10, 0.05) + _cases(1, 4, 0.02)


def _modal_set(modes):
    return ModalSet(tuple(Mode(w, z, f"m{i}", order=o) for i, (w, z, o) in enumerate(modes)))


@pytest.mark.parametrize(("ts_s", "modes"), CASES)
def test_n_min_equals_the_brute_force_scan(ts_s, modes):
    ms = _modal_set(modes)
    lb = lower_bound_taps(ms, ts_s)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = design_time_optimal(ms, ts_s)
    assert s.n_min >= lb + 3  # the premise: the bound is loose, the search has work to do
    assert s.n_min == brute_force_n_min(modes, ts_s, start=2)
    for w, z, _ in modes:  # and the taps do what they claim, by the formula of V
        assert residual_vibration(s.taps, ts_s, w, z) <= 1e-9


@pytest.mark.parametrize(("ts_s", "omegas"), [(0.002, (2.58, 3.55)), (0.001, (2.58, 3.73))])
def test_n_min_on_fine_grids_is_minimal(ts_s, omegas):
    # above ~600 taps the package searches a coarser grid first: n_min must still be the
    # first feasible length (the oracle checks n_min − 1 and n_min only: a scan is too long)
    modes = [(w, 0.01, 1) for w in omegas]
    s = design_time_optimal(_modal_set(modes), ts_s)
    assert s.n_min > 600
    assert feasible(modes, s.n_min, ts_s)
    assert not feasible(modes, s.n_min - 1, ts_s)
