"""Properties of the synthesized shapers over random admissible modes (hypothesis)."""

import itertools
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracles import residual_vibration, sigma, taylor_bound

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import design, smoothed_length
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.synthesis import FeasibilityLP, h2_daqp

TS = 0.01


@st.composite
def modal_sets(draw):
    k = draw(st.integers(1, 3))
    omegas = sorted(draw(st.lists(st.floats(1.5, 12.0), min_size=k, max_size=k)))
    for a, b in itertools.pairwise(omegas):
        if b < 1.05 * a:
            omegas = omegas[:1]
            break
    modes = [Mode(w, draw(st.floats(0.0, 0.1)), f"m{i}", order=draw(st.integers(0, 2)))
             for i, w in enumerate(omegas)]
    return ModalSet(tuple(modes))


def check_conditions(taps, modes):
    """Each mode's conditions through V(ω, ξ) itself, evaluated by the formula in ``oracles``
    (not by the package's rows): V = 0 at the mode, and near it V grows no faster than the
    Taylor remainder of order r + 1 allows (a mode of order r has r zero derivatives)."""
    for m in modes:
        assert residual_vibration(taps, TS, m.omega, m.xi) <= 1e-9, m
        s0 = sigma(m.omega, m.xi)
        for w, z in ((m.omega * (1 + DELTA), m.xi), (m.omega * (1 - DELTA), m.xi),
                     (m.omega, m.xi + DELTA), (m.omega, m.xi - DELTA)):
            bound = taylor_bound(taps, TS, sigma(w, z) - s0, m.order)
            assert residual_vibration(taps, TS, w, z) <= bound * (1 + 1e-6) + 1e-8, (m, w, z)


DELTA = 1e-3  # relative in ω, absolute in ξ


# derandomized: CI runs the same examples every time (a red CI should mean a regression)
SETTINGS = settings(max_examples=25, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(modal_sets(), st.floats(0.0, 1.0))
def test_designs_meet_every_condition(modes, s_f):
    s = design(modes, TS, s_f)
    assert s.n == smoothed_length(s.n_min, s_f)
    assert np.all(s.taps >= 0)
    assert abs(s.taps.sum() - 1) <= 1e-9
    check_conditions(s.taps, modes)
    assert np.all(s.sensitivity(modes.omega, modes.xi) <= 1e-9)


@SETTINGS
@given(modal_sets())
def test_n_min_is_minimal(modes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the s_f = 0 QP may fall back to the LP vertex
        s = design(modes, TS, 0.0)
    lp = FeasibilityLP(modes, TS, s.n_min)
    assert lp.solve(s.n_min) is not None
    assert lp.solve(s.n_min - 1) is None


@SETTINGS
@given(modal_sets(), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_h2_norm_does_not_grow_with_smoothing(modes, a, b):
    lo, hi = sorted((a, b))
    s_lo, s_hi = design(modes, TS, lo), design(modes, TS, hi)
    assert s_hi.h2_norm_sq <= s_lo.h2_norm_sq * (1 + 1e-9)


@SETTINGS
@given(modal_sets(), st.floats(0.05, 1.0))
def test_dual_newton_equals_daqp(modes, s_f):
    s = design(modes, TS, s_f)
    A, b = equality_system(modes, s.n, TS)
    ref = h2_daqp(A, b)
    assert ref is not None
    # close modes of order 2 make the rows nearly dependent: the two solvers then agree to
    # ~1e-7 in the taps and ~1e-6 in the norm (found by hypothesis: 7.0/7.5 rad/s, ZVDD)
    assert np.max(np.abs(A @ s.taps - b)) <= 1e-9
    np.testing.assert_allclose(s.taps, ref, atol=1e-6)
    assert s.h2_norm_sq == pytest.approx(ref @ ref, rel=1e-5)


@pytest.mark.parametrize(("w0", "s_f"), [(8.0, 0.5), (7.0, 0.25)])
def test_close_second_order_modes_agree_with_daqp(w0, s_f):
    # the two cases hypothesis found in CI
    modes = ModalSet((Mode(w0, 0.0, "a", order=2), Mode(w0 + 0.5, 0.0, "b", order=2)))
    s = design(modes, TS, s_f)
    A, b = equality_system(modes, s.n, TS)
    ref = h2_daqp(A, b)
    np.testing.assert_allclose(s.taps, ref, atol=1e-6)
    assert s.h2_norm_sq == pytest.approx(ref @ ref, rel=1e-5)


def test_thin_feasible_set_falls_back_to_the_vertex_with_a_warning():
    # found by hypothesis: at s_f = 0 the QP's feasible set is a sliver the solvers miss
    from flyingbelt.shaping import ShaperWarning

    modes = ModalSet((Mode(7.5, 0.0625, "a", order=2), Mode(8.0, 0.0625, "b", order=2)))
    with pytest.warns(ShaperWarning, match="time-optimal"):
        s = design(modes, TS, 0.0)
    assert np.all(s.taps >= 0) and abs(s.taps.sum() - 1) <= 1e-9
    check_conditions(s.taps, modes)
