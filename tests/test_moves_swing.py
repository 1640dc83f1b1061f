"""The swing integrals' gradients, and class shapers designed for their own moves."""

import math

import numpy as np
import pytest

from flyingbelt.moves.classes import design_class, worst_residual
from flyingbelt.moves.minimax import hat_basis
from flyingbelt.moves.swing import (
    amplitude_cuts,
    octagon_cuts,
    swing_gradients,
    swing_integrals,
    swing_residual,
)
from flyingbelt.shaping import design
from flyingbelt.shaping.turns import turn_residual


@pytest.mark.parametrize("move", [0.3, 2.0, math.pi])
def test_gradients_match_finite_differences(move):
    rng = np.random.default_rng(3)
    h = rng.random(60)
    h /= h.sum()
    gp, gm = swing_gradients(h, 0.01, move, 2.5)
    for j in (0, 17, 59):
        e = np.zeros_like(h)
        e[j] = 1e-6
        up, um = swing_integrals(h + e, 0.01, move, 2.5)
        dp, dm = swing_integrals(h - e, 0.01, move, 2.5)
        assert (up - dp) / 2e-6 == pytest.approx(gp[j], rel=1e-6)
        assert (um - dm) / 2e-6 == pytest.approx(gm[j], rel=1e-6)


PAIRS = [(2.0, 2.5), (math.pi, 2.6)]  # (move [rad], swing frequency [rad/s])


def random_knots(seed: int):
    """A generator, a hat basis over 61 taps and random knots x whose taps sum to 1."""
    rng = np.random.default_rng(seed)
    basis = hat_basis(61, 4)
    x = rng.random(basis.shape[1])
    return rng, basis, x / (basis @ x).sum()


def test_octagon_cuts_bound_each_integral_and_follow_it_to_first_order():
    rng, basis, x = random_knots(5)
    pairs = PAIRS
    rows, offsets = octagon_cuts(x, basis, 0.01, pairs)
    assert rows.shape == (2 * 2 * 8, basis.shape[1])  # pairs × (I₊, I₋) × 8 sides
    values = [v for d, w in pairs for v in swing_integrals(basis @ x, 0.01, d, w)]
    support = (rows @ x - offsets).reshape(len(values), 8)  # Re(ū·I) at x itself
    for v, s in zip(values, support, strict=True):
        assert abs(v) * math.cos(math.pi / 8) <= s.max() + 1e-12 <= abs(v) + 1e-12
    step = 1e-6 * rng.standard_normal(x.size)  # the linearisation at x + step
    moved = [v for d, w in pairs for v in swing_integrals(basis @ (x + step), 0.01, d, w)]
    exact = np.array([np.real(v * np.conj(u)) for v in moved
                      for u in np.exp(1j * np.pi * np.arange(8) / 4)])
    np.testing.assert_allclose(rows @ (x + step) - offsets, exact, atol=1e-10)


def test_amplitude_cuts_bound_the_swings_size_and_follow_it_to_first_order():
    """|I₊| + |I₋| (what a later turn can show of the swing) by the 64 sums of the two
    integrals' octagon sides: within cos(π/8) of it at x, and linear in x to first order."""
    rng, basis, x = random_knots(6)
    pairs = PAIRS
    rows, offsets = amplitude_cuts(x, basis, 0.01, pairs)
    assert rows.shape == (2 * 8 * 8, basis.shape[1])  # pairs × (u, v) sides
    support = (rows @ x - offsets).reshape(len(pairs), 64)  # Re(ū·I₊) + Re(v̄·I₋) at x
    for (d, w), s in zip(pairs, support, strict=True):
        size = sum(abs(v) for v in swing_integrals(basis @ x, 0.01, d, w))
        assert size * math.cos(math.pi / 8) <= s.max() + 1e-12 <= size + 1e-12
    step = 1e-6 * rng.standard_normal(x.size)
    sides = np.exp(1j * np.pi * np.arange(8) / 4)
    exact = []
    for d, w in pairs:
        i_plus, i_minus = swing_integrals(basis @ (x + step), 0.01, d, w)
        exact += [np.real(i_plus * np.conj(u)) + np.real(i_minus * np.conj(v))
                  for u in sides for v in sides]
    np.testing.assert_allclose(rows @ (x + step) - offsets, exact, atol=1e-10)


def test_residual_equals_the_turn_closed_form():
    h = np.random.default_rng(4).random(80)
    h /= h.sum()
    for move in (0.1, 1.0, math.pi):
        assert swing_residual(h, 0.01, move, 2.6) == pytest.approx(
            turn_residual(h, 0.01, move, 2.6), rel=1e-12)
    assert swing_residual(np.array([1.0]), 0.01, 2.0, 2.6) == pytest.approx(
        2 * math.sin(1.0), rel=1e-12)  # a bare step: |e^{iD} − 1|


def test_a_class_shaper_beats_the_plain_one_on_its_moves(paper_linear):
    modes = paper_linear.modal_set()
    w = modes[0].omega
    plain = design(modes, 0.01, 0.15)
    large = design_class(modes, 0.01, 0.15, math.radians(60), math.pi, spread=0.05)
    worst_plain = worst_residual(plain.taps, 0.01, math.radians(60), math.pi, [w], 0.05)
    worst_large = worst_residual(large.taps, 0.01, math.radians(60), math.pi, [w], 0.05)
    assert worst_large < 0.1 * worst_plain
    assert large.residual_at_modes() == pytest.approx([0.0] * 3, abs=1e-8)  # zeros kept
    assert 0.3 * w < large.meta["node_rad_s"] < w
    with pytest.raises(ValueError, match="d_lo < d_hi"):
        design_class(modes, 0.01, 0.15, 2.0, 1.0)


def test_three_equal_steps_cancel_the_swing_of_a_half_turn():
    # impulses at 0, T, 2T (T = π/ω): I± = Δw₀ − Δw₁ + Δw₂ with w = e^{iα}; 60° steps make
    # Δw₁ = −1 = Δw₀ + Δw₂, so I± = 0 — while the linear ZVD split (¼, ½, ¼) leaves a swing
    ts, half = 1e-3, 1000
    omega = math.pi / (half * ts)
    thirds, zvd = np.zeros(2 * half + 1), np.zeros(2 * half + 1)
    thirds[[0, half, 2 * half]] = 1 / 3
    zvd[[0, half, 2 * half]] = [0.25, 0.5, 0.25]
    assert swing_residual(thirds, ts, math.pi, omega) < 1e-12
    assert swing_residual(zvd, ts, math.pi, omega) > 0.1
    assert swing_residual(zvd, ts, 1e-3, omega) < 1e-8  # ZVD: linear, right for small moves
