"""How the turn's swing grows with the move for a shaper that cancels the swing mode linearly.

Expanding e^{iDa} = 1 + iDa − D²a²/2 + O(D³) in I± = Σ (e^{iDa_{k+1}} − e^{iDa_k}) e^{∓iωt_k}:
the first-order term is iD·H(±iω), zero for a shaper of the mode; the second is the rest point's
radial drag ρ(1 − cos α), driven by a(t)², which no linear condition constrains:

    I± = −(D²/2) Σ_k h_k (2a_k + h_k) e^{∓iωt_k} + O(D³).

So the plain H2 shaper's residual grows as D² (not D³) for small moves.
"""

import math

import numpy as np
import pytest

from flyingbelt.moves.swing import swing_integrals
from flyingbelt.shaping import design
from flyingbelt.shaping.turns import turn_residual
from flyingbelt.units import DEG


def _second_order(taps, ts_s, omega):
    a = np.concatenate([[0.0], np.cumsum(taps)])[:-1]
    t = np.arange(taps.size) * ts_s
    return [abs(np.sum(taps * (2 * a + taps) * np.exp(s * 1j * omega * t))) / 2
            for s in (-1.0, 1.0)]


def test_the_plain_shapers_residual_is_the_square_law(paper_linear):
    modes = paper_linear.modal_set()
    w = modes[0].omega
    h2 = design(modes, 0.01, 0.15)
    assert abs(np.sum(h2.taps * np.exp(-1j * w * np.arange(h2.n) * 0.01))) < 1e-12  # H(iω) = 0
    coeffs = _second_order(h2.taps, 0.01, w)
    for d in (0.5 * DEG, 2 * DEG):
        i_plus, i_minus = swing_integrals(h2.taps, 0.01, d, w)
        assert abs(i_plus) == pytest.approx(d**2 * coeffs[0], rel=2 * d)
        assert abs(i_minus) == pytest.approx(d**2 * coeffs[1], rel=2 * d)
    # the log-log slope of R between 1° and 2°: 2, where a cube law would give 3
    slope = math.log(turn_residual(h2.taps, 0.01, 2 * DEG, w) /
                     turn_residual(h2.taps, 0.01, 1 * DEG, w)) / math.log(2)
    assert slope == pytest.approx(2.0, abs=0.02)


def test_an_unshaped_step_grows_linearly():
    # one tap: a 180° jump, I± = e^{iD} − 1, so R = |e^{iD} − 1| = 2 sin(D/2) ≈ D
    for d in (1 * DEG, 90 * DEG, 180 * DEG):
        assert turn_residual(np.array([1.0]), 0.01, d, 2.5) == pytest.approx(2 * math.sin(d / 2),
                                                                             rel=1e-12)
