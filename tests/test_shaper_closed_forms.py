"""The LP against the closed-form ZV/ZVD/ZVDD shapers, and the classic shapers' own claims."""

import math

import numpy as np
import pytest

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import classic, design_time_optimal
from flyingbelt.shaping.conditions import sensitivity_impulses

TS = 0.01


def closed_form(order: int, xi: float) -> np.ndarray:
    k = math.exp(-xi * math.pi / math.sqrt(1 - xi * xi))
    a = np.array([math.comb(order + 1, i) * k**i for i in range(order + 2)])
    return a / a.sum()


@pytest.mark.parametrize("order", [0, 1, 2])
@pytest.mark.parametrize("xi", [0.0, 0.02, 0.1])
@pytest.mark.parametrize("half_period_samples", [37, 120])
def test_lp_reproduces_closed_form_shapers(order, xi, half_period_samples):
    # choose ω so that the damped half period π/ω_d is a whole number of samples
    w_d = math.pi / (half_period_samples * TS)
    mode = Mode(w_d / math.sqrt(1 - xi * xi), xi, "m", order=order)
    s = design_time_optimal(ModalSet((mode,)), TS)
    assert s.n_min == s.n == (order + 1) * half_period_samples + 1
    nonzero = np.flatnonzero(s.taps > 1e-12)
    np.testing.assert_array_equal(nonzero, np.arange(order + 2) * half_period_samples)
    np.testing.assert_allclose(s.taps[nonzero], closed_form(order, xi), rtol=0, atol=1e-9)


@pytest.mark.parametrize("name", ["zv", "mzv", "zvd", "zvdd", "2hump_ei"])
@pytest.mark.parametrize("xi", [0.0, 0.05])
def test_zero_vibration_shapers_cancel_their_mode(name, xi):
    a, t = classic.continuous(name, 2.0, xi)
    assert a.sum() == pytest.approx(1.0) and np.all(a > 0)
    assert sensitivity_impulses(a, t, 2.0, xi)[0] < 1e-12


@pytest.mark.parametrize("name", ["ei", "3hump_ei"])
def test_ei_shapers_leave_their_tolerance_at_the_design_frequency(name):
    a, t = classic.continuous(name, 2.0, 0.0)
    assert sensitivity_impulses(a, t, 2.0, 0.0)[0] == pytest.approx(classic.V_TOL, abs=1e-12)


@pytest.mark.parametrize(("name", "zeros"), [("ei", 2), ("2hump_ei", 3), ("3hump_ei", 4)])
def test_ei_humps_stay_within_tolerance(name, zeros):
    # between its outermost zeros an EI shaper's residual never exceeds the tolerance
    a, t = classic.continuous(name, 2.0, 0.0)
    w = np.linspace(1.0, 3.0, 20001)
    v = sensitivity_impulses(a, t, w, 0.0)
    minima = np.flatnonzero((v[1:-1] < v[:-2]) & (v[1:-1] < v[2:]) & (v[1:-1] < 1e-3)) + 1
    assert len(minima) == zeros
    inner = v[minima[0]:minima[-1] + 1]
    assert np.max(inner) == pytest.approx(classic.V_TOL, abs=1e-6)


def test_digitizing_keeps_sum_and_delay():
    a, t = classic.continuous("zvd", 2.3, 0.03)
    taps = classic.digitize(a, t, TS)
    assert taps.sum() == pytest.approx(1.0, abs=1e-15)
    assert taps @ (np.arange(taps.size) * TS) == pytest.approx(a @ t, abs=1e-12)


def test_unknown_classic_shaper():
    with pytest.raises(ValueError, match="unknown shaper 'zzz'"):
        classic.continuous("zzz", 2.0)
