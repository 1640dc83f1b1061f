"""Shaper.filter (float64) and the float32 streaming step()."""

import numpy as np
import pytest

from flyingbelt.shaping import classic_shaper, design, paper_modes
from flyingbelt.shaping.shaper import Shaper


@pytest.fixture(scope="module")
def shaper():
    return design(paper_modes(), 0.01, 0.15)


def test_filter_is_the_convolution(shaper):
    rng = np.random.default_rng(1)
    u = rng.normal(size=800)
    y = shaper.filter(u, initial=0.0)
    ref = np.convolve(u, shaper.taps)[:800]
    np.testing.assert_allclose(y, ref, atol=1e-13)


def test_step_response_is_monotone_and_reaches_the_target(shaper):
    y = shaper.filter(np.r_[0.0, np.full(shaper.n + 10, 3.0)])
    assert np.all(np.diff(y) >= -1e-15)  # h >= 0: no overshoot, no reversal
    assert y[-1] == pytest.approx(3.0, abs=1e-12)
    assert y[shaper.n - 1] < 3.0 and y[shaper.n] == pytest.approx(3.0, abs=1e-12)


def test_stream_matches_filter_in_float32(shaper):
    rng = np.random.default_rng(2)
    u = np.cumsum(rng.normal(size=1200)) * 100  # a wandering target in steps
    ref = shaper.filter(u, initial=u[0])
    s = shaper.stream(initial=float(np.float32(u[0])))
    y = s.run(u)
    assert y.dtype == np.float32
    np.testing.assert_allclose(y, ref, rtol=0, atol=2e-6 * np.max(np.abs(u)))


def test_stream_of_a_constant_stays_put(shaper):
    s = shaper.stream(initial=1234.5)
    assert all(s.step(1234.5) == pytest.approx(1234.5, abs=1e-3) for _ in range(shaper.n + 5))


def test_shaper_rejects_bad_taps():
    with pytest.raises(ValueError, match="finite"):
        Shaper(np.array([0.5, np.nan]), 0.01)
    with pytest.raises(ValueError, match="non-empty"):
        Shaper(np.array([]), 0.01)


def test_classic_digitized_band_and_norm():
    z = classic_shaper("zvd", 2.58, 0.0, 0.01)
    lo, hi = z.band(2.58)
    assert lo < 2.58 < hi
    assert z.sensitivity(lo)[0] == pytest.approx(0.05, abs=2e-3)
    assert z.h2_norm_sq == pytest.approx(np.sum(z.taps**2))
