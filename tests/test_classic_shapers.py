"""Classic shapers against independent closed forms: the textbook ZV/ZVD, Singhose's EI
conditions at any damping (V evaluated here by its own closed form), and V's normalisation."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from flyingbelt.shaping import classic
from flyingbelt.shaping.conditions import sensitivity_impulses

W0 = 2.0  # rad/s
V_TOL = 0.05


def residual(a, t, w, xi):
    """Singhose's V(ω, ζ) = e^{−ζω t_n} √(C² + S²) / Σ A with
    C, S = Σ A_i e^{ζω t_i} cos(ω_d t_i), sin(ω_d t_i)."""
    a, t = np.asarray(a, float), np.asarray(t, float)
    wd = w * math.sqrt(1 - xi * xi)
    pairs = list(zip(a, t, strict=True))
    c = sum(ai * math.exp(xi * w * (ti - t[-1])) * math.cos(wd * ti) for ai, ti in pairs)
    s = sum(ai * math.exp(xi * w * (ti - t[-1])) * math.sin(wd * ti) for ai, ti in pairs)
    return math.hypot(c, s) / a.sum()


def extrema(a, t, xi):
    """(hump peaks, zeros) of V in the stop band — the minima below 3 % and the maxima between
    them (not the side lobes) — each refined by a bounded 1-D search."""
    grid = np.linspace(0.3 * W0, 2.5 * W0, 4001)
    v = np.array([residual(a, t, w, xi) for w in grid])
    peaks, zeros = [], []
    for i in range(1, grid.size - 1):
        if v[i] > 0.1:
            continue
        bounds = (grid[i - 1], grid[i + 1])
        if v[i] >= v[i - 1] and v[i] >= v[i + 1]:
            r = minimize_scalar(lambda w: -residual(a, t, w, xi), bounds=bounds,
                                method="bounded", options={"xatol": 1e-12})
            peaks.append((r.x, -r.fun))
        elif v[i] <= v[i - 1] and v[i] <= v[i + 1]:
            r = minimize_scalar(lambda w: residual(a, t, w, xi), bounds=bounds,
                                method="bounded", options={"xatol": 1e-12})
            if r.fun < 0.03:
                zeros.append((r.x, r.fun))
    return [p for p in peaks if zeros[0][0] < p[0] < zeros[-1][0]], zeros


@pytest.mark.parametrize("xi", [0.0, 0.01, 0.1, 0.3])
def test_zv_and_zvd_are_the_textbook_shapers(xi):
    k = math.exp(-xi * math.pi / math.sqrt(1 - xi * xi))
    half = math.pi / (W0 * math.sqrt(1 - xi * xi))  # half a damped period [s]
    a, t = classic.continuous("zv", W0, xi)
    np.testing.assert_allclose(a, [1 / (1 + k), k / (1 + k)], rtol=0, atol=1e-15)
    np.testing.assert_allclose(t, [0, half], rtol=0, atol=1e-15)
    a, t = classic.continuous("zvd", W0, xi)
    np.testing.assert_allclose(a, np.array([1, 2 * k, k * k]) / (1 + k) ** 2, rtol=0, atol=1e-15)
    np.testing.assert_allclose(t, [0, half, 2 * half], rtol=0, atol=1e-15)


@pytest.mark.parametrize("xi", [0.0, 0.05, 0.2])
def test_mzv_cancels_its_mode_within_three_quarters_of_a_period(xi):
    a, t = classic.continuous("mzv", W0, xi)
    period = 2 * math.pi / (W0 * math.sqrt(1 - xi * xi))
    np.testing.assert_allclose(t, [0, 0.375 * period, 0.75 * period], atol=1e-15)
    assert residual(a, t, W0, xi) < 1e-15


@pytest.mark.parametrize(("name", "humps", "zero_at_w0"),
                         [("ei", 1, False), ("2hump_ei", 2, True), ("3hump_ei", 3, False)])
@pytest.mark.parametrize("xi", [0.0, 0.05, 0.1, 0.2])
def test_ei_humps_reach_the_tolerance_exactly_and_the_zeros_are_zero(name, humps, zero_at_w0, xi):
    a, t = classic.continuous(name, W0, xi)
    assert np.all(a > 0) and np.all(np.diff(t) > 0) and a.sum() == pytest.approx(1, abs=1e-15)
    assert len(a) == humps + 2
    peaks, zeros = extrema(a, t, xi)
    assert len(peaks) == humps and len(zeros) == humps + 1
    np.testing.assert_allclose([v for _, v in peaks], V_TOL, rtol=0, atol=1e-9)
    np.testing.assert_allclose([v for _, v in zeros], 0.0, rtol=0, atol=1e-7)
    # the design frequency is the middle hump (1, 3 humps) or the middle zero (2 humps)
    middle = zeros[humps // 2] if zero_at_w0 else peaks[humps // 2]
    assert middle[0] == pytest.approx(W0, rel=1e-6)
    assert residual(a, t, W0, xi) == pytest.approx(0.0 if zero_at_w0 else V_TOL, abs=1e-12)


def test_undamped_ei_is_singhose_closed_form():
    # EI (Singhose 1994): (1 + V)/4, (1 − V)/2, (1 + V)/4 at 0, T/2, T
    a, t = classic.continuous("ei", W0, 0.0)
    period = 2 * math.pi / W0
    np.testing.assert_allclose(a, [(1 + V_TOL) / 4, (1 - V_TOL) / 2, (1 + V_TOL) / 4],
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(t, [0, period / 2, period], rtol=0, atol=1e-15)


@pytest.mark.parametrize(("scaled", "name"), [(classic.ei_scaled, "ei"),
                                              (classic.ei2_scaled, "2hump_ei"),
                                              (classic.ei3_scaled, "3hump_ei")])
def test_k_scaled_ei_shapers_miss_the_conditions_when_damped(scaled, name):
    # what the exact solution fixes: scaling the undamped shaper by powers of K at ζ = 0.1
    a, t = scaled(W0 / (2 * math.pi), 0.1)
    peaks, zeros = extrema(a, t, 0.1)
    assert max(v for _, v in peaks) < 0.04  # the humps stay far below the 5 % they are for
    assert max(v for _, v in zeros) > 5e-3  # and the zeros are not zero
    exact = classic.continuous(name, W0, 0.1)
    assert not np.allclose(exact[0], np.asarray(a) / np.sum(a), atol=1e-3)


@pytest.mark.parametrize("xi", [0.0, 0.1])
def test_sensitivity_of_impulses_is_relative_to_their_sum(xi):
    rng = np.random.default_rng(3)
    a, t = rng.uniform(0.1, 1, 4), np.sort(rng.uniform(0, 3, 4))
    w = np.linspace(0.5, 6, 50)
    expected = [residual(a, t, x, xi) for x in w]
    np.testing.assert_allclose(sensitivity_impulses(7.3 * a, t, w, xi), expected, atol=1e-14)


def test_undamped_zv_sensitivity_is_a_cosine():
    # V(ω) = |cos(π ω / (2 ω0))| for impulses of equal (unnormalised) size half a period apart
    w = np.linspace(0.1, 8, 200)
    v = sensitivity_impulses([1.0, 1.0], [0.0, math.pi / W0], w, 0.0)
    np.testing.assert_allclose(v, np.abs(np.cos(np.pi * w / (2 * W0))), atol=1e-14)


def test_impulses_without_positive_sum_are_refused():
    with pytest.raises(ValueError, match="positive sum"):
        sensitivity_impulses([1.0, -1.0], [0.0, 1.0], 2.0)


def test_ei_beyond_its_damping_range_says_what_to_use():
    with pytest.raises(ValueError, match=r"no 3-hump EI shaper found at xi = 0.6 .*use zvd"):
        classic.continuous("3hump_ei", W0, 0.6)
