"""The fast n_min search (column generation on one HiGHS model, caches for repeated designs)
decides every length as the full LP does and gives the same designs, cold or warm."""

import numpy as np
import pytest
from scipy.optimize import linprog
from threadpoolctl import threadpool_info

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import cache, design, design_time_optimal, paper_modes, synthesis
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.lp import WorkingSetLP, working_set_lp
from flyingbelt.shaping.synthesis import FeasibilityLP, time_optimal
from flyingbelt.shaping.threads import one_blas_thread

TS = 0.01
CASES = [
    paper_modes(),
    ModalSet((Mode(2.0, 0.0, "a", order=0),)),
    ModalSet((Mode(3.1, 0.05, "a", order=2), Mode(7.7, 0.02, "b", order=1))),
    ModalSet((Mode(1.7, 0.08, "a", order=1), Mode(4.0, 0.0, "b", order=0),
              Mode(9.5, 0.1, "c", order=2))),
]


@pytest.fixture(autouse=True)
def cold():
    cache.clear()
    yield
    cache.clear()


@pytest.mark.parametrize("modes", CASES)
def test_working_set_decides_each_length_as_the_full_lp(modes):
    n_min, _ = time_optimal(modes, TS)
    n_cols = n_min + 30
    A, b = equality_system(modes, n_cols, TS)
    full = FeasibilityLP(modes, TS, n_cols)
    for n in range(max(2, n_min - 3), n_min + 3):
        decided, h = working_set_lp(A, b).solve(n)  # a fresh working set for each length
        assert decided
        assert (h is not None) == (full.solve(n) is not None) == (n >= n_min)


def test_farkas_pricing_finds_the_columns_a_working_set_lacks():
    # start from the first tap alone: infeasible on the set, feasible on all columns
    modes = paper_modes()
    n_min, _ = time_optimal(modes, TS)
    A, b = equality_system(modes, n_min + 20, TS)
    cost = np.arange(A.shape[1]) / A.shape[1]
    decided, h = WorkingSetLP(A, b, cost, np.array([0])).solve(n_min)
    assert decided and h is not None
    assert np.max(np.abs(A[:, :n_min] @ h - b)) < 1e-9 and np.min(h) >= 0
    decided, h = WorkingSetLP(A, b, cost, np.array([0])).solve(n_min - 1)
    assert decided and h is None


@pytest.mark.parametrize("modes", CASES)
def test_time_optimal_taps_are_the_earliest_mass_vertex(modes):
    s = design_time_optimal(modes, TS)
    A, b = equality_system(modes, s.n, TS)
    ref = linprog(np.arange(s.n), A_eq=A, b_eq=b, bounds=(0, None), method="highs")
    assert ref.status == 0
    assert s.taps @ np.arange(s.n) == pytest.approx(ref.fun, rel=1e-9)
    assert np.max(np.abs(A @ s.taps - b)) < 1e-9


@pytest.mark.parametrize("modes", CASES)
def test_warm_designs_equal_cold_ones(modes):
    cold_h2 = design(modes, TS, 0.15)
    other = design(modes, TS, 0.6)  # a slider moved in between
    warm = design(modes, TS, 0.15)
    cache.clear()
    again = design(modes, TS, 0.15)
    assert warm.n_min == cold_h2.n_min == other.n_min == again.n_min
    np.testing.assert_array_equal(warm.taps, cold_h2.taps)
    np.testing.assert_array_equal(again.taps, cold_h2.taps)


def test_a_short_first_guess_grows_to_the_same_n_min(monkeypatch):
    modes = CASES[2]
    expected = design(modes, TS, 0.15)
    cache.clear()
    monkeypatch.setattr(synthesis, "upper_estimate_taps", synthesis.lower_bound_taps)
    s = design(modes, TS, 0.15)
    assert s.n_min == expected.n_min
    np.testing.assert_allclose(s.taps, expected.taps, atol=1e-12)


def test_undecided_working_set_falls_back_to_the_full_model(monkeypatch):
    modes = CASES[3]
    expected = design_time_optimal(modes, TS)
    cache.clear()
    monkeypatch.setattr(WorkingSetLP, "solve", lambda self, end, max_rounds=200: (False, None))
    s = design_time_optimal(modes, TS)
    assert s.n_min == expected.n_min
    np.testing.assert_allclose(s.taps, expected.taps, atol=1e-9)


def test_one_blas_thread_while_designing():
    with one_blas_thread():
        assert all(lib["num_threads"] == 1 for lib in threadpool_info()
                   if lib["user_api"] == "blas")


def test_cached_designs_are_kept_apart_by_modes_and_ts():
    a, b = paper_modes(0.01), paper_modes(0.03)
    close_ts = TS * (1 + 1e-6)  # the same LP size as at TS, another grid
    assert synthesis.upper_estimate_taps(a, close_ts) == synthesis.upper_estimate_taps(a, TS)
    runs = ((a, TS), (a, close_ts), (a, 0.005), (b, TS))
    cold = {}
    for modes, ts in runs:
        cache.clear()
        cold[modes, ts] = design_time_optimal(modes, ts), design(modes, ts, 0.15)
    cache.clear()
    for modes, ts in (*runs, runs[0]):  # the caches now hold the other designs too
        for s, ref in zip((design_time_optimal(modes, ts), design(modes, ts, 0.15)),
                          cold[modes, ts], strict=True):
            assert s.n_min == ref.n_min
            np.testing.assert_array_equal(s.taps, ref.taps)
