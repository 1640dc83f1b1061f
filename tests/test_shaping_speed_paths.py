"""The fast design's own shortcuts give what the plain computation gives: the n_min proof read
off the LP vertex's basis (against scipy's LP on rows written from V's definition, and against
vertices that are not the shortest), the condition rows as prefixes of longer ones, LAPACK's
pivoted QR called directly, one BLAS-thread limit per design, reused HiGHS instances."""

import itertools
import threading

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracles import brute_force_n_min, feasible
from scipy.optimize import linprog
from threadpoolctl import threadpool_info

from flyingbelt import shaping_reference
from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import cache, conditions, design, design_time_optimal, lp, paper_modes
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.synthesis import lower_bound_taps
from flyingbelt.shaping.threads import one_blas_thread

TS = 0.02  # a coarse grid: the brute-force scans stay short
SETTINGS = settings(max_examples=20, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


@pytest.fixture(autouse=True)
def cold():
    cache.clear()
    yield
    cache.clear()


@st.composite
def modes_tuples(draw):
    """(ω, ξ, order) per mode, at least 8 % apart."""
    k = draw(st.integers(1, 3))
    omegas = sorted(draw(st.lists(st.floats(1.5, 9.0), min_size=k, max_size=k)))
    if any(b < 1.08 * a for a, b in itertools.pairwise(omegas)):
        omegas = omegas[:1]
    return tuple((w, draw(st.floats(0.0, 0.08)), draw(st.integers(0, 2))) for w in omegas)


def modal_set(modes):
    return ModalSet(tuple(Mode(w, z, f"m{i}", order=o) for i, (w, z, o) in enumerate(modes)))


@SETTINGS
@given(modes_tuples())
def test_the_vertex_proof_only_claims_what_is_true(modes):
    ms = modal_set(modes)
    s = design_time_optimal(ms, TS)
    # the scan from the provable lower bound ends at n_min only if the bound does not overshoot
    n_min = brute_force_n_min(modes, TS, start=lower_bound_taps(ms, TS))
    assert s.n_min == n_min
    assert not feasible(modes, n_min - 1, TS)
    A, b = equality_system(ms, n_min + 25, TS)
    taps = np.concatenate([s.taps, np.zeros(25)])
    if lp.last_tap_needed(A, b, taps):
        assert not feasible(modes, n_min - 1, TS)
    # a vertex that ends later than n_min (the latest-mass one over all columns): the proof
    # must not claim that its length is needed
    late = linprog(-np.arange(A.shape[1]), A_eq=A, b_eq=b, bounds=(0, None), method="highs")
    assert late.status == 0
    x = np.where(late.x > 1e-12, late.x, 0.0)
    assert lp.length_of(x) > n_min
    assert not lp.last_tap_needed(A, b, x)



def test_the_vertex_proof_on_one_row_and_the_dc_row_is_the_interval_test():
    # A = [v; 1], b = [b0; 1]: h >= 0 on columns j < L - 1 exists iff b0 lies within
    # [min v_j, max v_j] over them. Every vertex of two columns i < L - 1 bracketing b0: the
    # proof claims only what the interval says, and claims it whenever it holds
    rng = np.random.default_rng(7)
    claimed = refused = 0
    for v in [np.array([0.0, 0.2, 0.4, 0.6, 1.0]), *rng.uniform(-1, 1, (30, 6))]:
        A = np.vstack([v, np.ones(v.size)])
        for last, i in itertools.combinations(range(v.size), 2):
            last, i = max(last, i), min(last, i)
            for w in (0.1, 0.5, 0.9):
                b0 = v[i] + w * (v[last] - v[i])
                h = np.zeros(v.size)
                h[last], h[i] = w, 1 - w
                lo, hi = v[:last].min(), v[:last].max()
                shorter = lo - 1e-9 <= b0 <= hi + 1e-9
                clear = min(abs(b0 - lo), abs(b0 - hi)) > 1e-6  # not on the interval's end
                got = lp.last_tap_needed(A, np.array([b0, 1.0]), h)
                assert not (got and shorter), (v, i, last, w)
                if clear and not shorter:
                    assert got, (v, i, last, w)
                claimed, refused = claimed + got, refused + (not got)
    assert claimed > 50 and refused > 50


@settings(max_examples=10, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(modes_tuples())
def test_fast_time_optimal_designs_equal_the_cvxpy_statement(modes):
    # (the H2 taps are checked against DAQP in test_shaper_properties: cvxpy's default QP
    # solver leaves taps of -1e-5 on some of these modes)
    ms = modal_set(modes)
    fast = design_time_optimal(ms, TS)
    n_min, taps = shaping_reference.time_optimal(ms, TS)  # a new cvxpy problem per length
    assert fast.n_min == n_min
    np.testing.assert_allclose(fast.taps, taps, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("ts", [0.01, 0.001])
def test_the_vertex_proof_spares_the_solver_run_for_the_paper_modes(ts, monkeypatch):
    calls = []
    solve = lp.WorkingSetLP.solve
    monkeypatch.setattr(lp.WorkingSetLP, "solve",
                        lambda self, end, **kw: calls.append(end) or solve(self, end, **kw))
    s = design_time_optimal(paper_modes(), ts)
    assert len(calls) == 1  # the search over all columns only: n_min − 1 proven without it
    assert not feasible([(m.omega, m.xi, m.order) for m in paper_modes()], s.n_min - 1, ts)


def test_rows_cut_from_longer_ones_equal_rows_computed_for_their_length():
    modes = ModalSet((Mode(3.1, 0.05, "a", order=2), Mode(7.7, 0.02, "b", order=1)))
    lengths = (300, 120, 301, 1000, 999)  # shorter, within the room, beyond it, shorter
    for n in lengths:
        A, b = cache.equality(modes, n, TS)
        A0, b0 = equality_system(modes, n, TS)
        np.testing.assert_array_equal(A, A0)
        np.testing.assert_array_equal(b, b0)
    assert cache.rows(modes, TS, 999).shape == (18, 999)  # ZVDD 12 rows, ZVD 6


@pytest.mark.parametrize("shape", [(450, 12), (40, 6), (5, 12)])
def test_direct_lapack_qr_equals_scipys(shape):
    rng = np.random.default_rng(shape[0])
    a = rng.standard_normal(shape)
    a[:, 3] = 2 * a[:, 1] - a[:, 2]  # rank deficient
    d, piv = conditions._pivoted_qr_diagonal(a)
    R, piv0 = sla.qr(a, mode="r", pivoting=True, check_finite=False)
    np.testing.assert_array_equal(piv, piv0)
    np.testing.assert_array_equal(d, np.abs(np.diag(R)))


def _blas_threads():
    return {lib["num_threads"] for lib in threadpool_info() if lib["user_api"] == "blas"}


def test_nested_blas_limits_hold_until_the_outer_one_ends():
    with one_blas_thread():
        with one_blas_thread():
            assert _blas_threads() == {1}
        assert _blas_threads() == {1}  # the inner exit keeps the outer's limit
    with one_blas_thread():
        assert _blas_threads() == {1}


def test_overlapping_designs_in_two_threads_keep_one_blas_thread_until_both_end():
    before = _blas_threads()
    inside, release = threading.Event(), threading.Event()

    def worker():
        with one_blas_thread():
            inside.set()
            release.wait(timeout=60)

    t = threading.Thread(target=worker)
    t.start()
    assert inside.wait(timeout=60)
    with one_blas_thread():
        release.set()
        t.join(timeout=60)  # the worker's design ends while this one goes on
        assert not t.is_alive()
        assert _blas_threads() == {1}
    assert _blas_threads() == before


def test_reused_highs_instances_give_the_designs_of_fresh_ones():
    a = ModalSet((Mode(3.1, 0.05, "a", order=2), Mode(7.7, 0.02, "b", order=1)))
    b = ModalSet((Mode(1.7, 0.08, "a", order=1), Mode(4.0, 0.0, "b", order=0)))
    fresh = {}
    for modes in (a, b):
        cache.clear()
        cache._SPARE_HIGHS.clear()
        fresh[modes] = design(modes, 0.01, 0.15)
    design(paper_modes(), 0.01, 0.15)
    cache.clear()  # the instances of b's and the paper modes' LPs are spare now
    assert len(cache._SPARE_HIGHS) == 2
    for modes in (a, b, a, b):  # new, new, then cached: each keeps its own instance
        s = design(modes, 0.01, 0.15)
        assert s.n_min == fresh[modes].n_min
        np.testing.assert_array_equal(s.taps, fresh[modes].taps)
