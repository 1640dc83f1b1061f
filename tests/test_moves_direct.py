"""The direct class shaper: the swing cancelled at its design move, within the stage's limits."""

import math

import numpy as np
import pytest

from flyingbelt.moves.direct import design_direct
from flyingbelt.moves.swing import swing_residual
from flyingbelt.planning import shaped_reference, stepper
from flyingbelt.shaping import design
from flyingbelt.units import DEG

LIMITS = (180 * DEG, 720 * DEG)


@pytest.fixture(scope="module")
def direct(paper_linear):
    return design_direct(paper_linear.modal_set(), 0.01, 580, math.pi, math.pi, *LIMITS)


def test_the_stage_follows_it_exactly(direct):
    shaper, _ = direct
    t, ref = shaped_reference(shaper, math.pi, 8.0)
    _, report = stepper(t, ref, *LIMITS, rest_rad=np.where(t > 0, math.pi, 0.0))
    assert report.limited_s == 0.0  # the follower never fell back to its trapezoid
    plain = design(shaper.modes, 0.01, 0.15)
    t, ref = shaped_reference(plain, math.pi, 8.0)
    _, plain_report = stepper(t, ref, *LIMITS, rest_rad=np.where(t > 0, math.pi, 0.0))
    assert plain_report.limited_s > 0.0  # the plain H2 shaper's first tap is a velocity step


def test_it_cancels_the_swing_and_keeps_the_torsion_zeros(direct, paper_linear):
    shaper, residual = direct
    modes = paper_linear.modal_set()
    w = modes[0].omega
    assert residual == pytest.approx(swing_residual(shaper.taps, 0.01, math.pi, w), abs=1e-12)
    plain = design(modes, 0.01, 0.15)
    assert residual < 0.05 * swing_residual(plain.taps, 0.01, math.pi, w)
    assert shaper.sensitivity(modes[1].omega)[0] < 1e-8  # the torsion's zero
    assert np.all(shaper.taps >= 0) and shaper.taps.sum() == pytest.approx(1.0, abs=1e-12)


def test_too_few_taps_and_bad_moves_are_named(paper_linear):
    modes = paper_linear.modal_set()
    with pytest.raises(ValueError, match="allow more taps"):
        design_direct(modes, 0.01, 60, math.pi, math.pi, *LIMITS)
    with pytest.raises(ValueError, match="move_rad"):
        design_direct(modes, 0.01, 500, 4.0, 3.0, *LIMITS)
