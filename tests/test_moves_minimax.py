"""The minimax class shaper: robust swing cancellation within what the stage can follow."""

import math

import numpy as np
import pytest

from flyingbelt.moves.evaluate import run_targets
from flyingbelt.moves.minimax import Limits, design_minimax, hat_basis, worst_swing
from flyingbelt.moves.settle import move_settle
from flyingbelt.moves.strategy import MINIMAX_TAPS, move_aware_minimax, single
from flyingbelt.planning import shaped_reference, stepper
from flyingbelt.shaping import design
from flyingbelt.shaping.turns import turn_residual
from flyingbelt.units import DEG

LIMITS = Limits(180 * DEG, 720 * DEG)


@pytest.fixture(scope="module")
def strategy(paper_linear):
    return move_aware_minimax(paper_linear.modal_set())


def test_hat_basis_interpolates_linearly_between_knots():
    basis = hat_basis(13, 4)
    knots = np.array([0.3, 1.0, -2.0, 0.5])
    np.testing.assert_allclose(basis @ knots, np.interp(np.arange(13), [0, 4, 8, 12], knots),
                               atol=1e-15)
    with pytest.raises(ValueError, match="multiple of the knot step"):
        hat_basis(12, 4)


def test_margins_leave_room_for_the_whole_step_rounding():
    # 180°/s at 10 ms and 10 000 steps/rev is 50 steps per tick: one of them is the margin
    assert LIMITS.v_margin(0.01) == pytest.approx(49 / 50, rel=1e-12)
    # 720°/s² is 2 steps per tick²; rounding moves the change by < 2 steps: half is left
    assert LIMITS.a_margin(0.01) == pytest.approx(0.5, rel=1e-12)
    assert Limits(180 * DEG, 1440 * DEG).a_margin(0.01) == pytest.approx(0.75, rel=1e-12)
    with pytest.raises(ValueError, match="under two steps per tick"):
        Limits(0.001, 1.0).v_margin(0.01)
    with pytest.raises(ValueError, match="rounding alone"):
        Limits(180 * DEG, 360 * DEG).a_margin(0.01)


def test_the_stage_follows_the_large_class_exactly(strategy):
    large = strategy.shaper_for(math.pi)
    assert large.n == MINIMAX_TAPS
    assert np.all(large.taps >= 0) and large.taps.sum() == pytest.approx(1.0, abs=1e-12)
    t, ref = shaped_reference(large, math.pi, 8.0)
    _, report = stepper(t, ref, LIMITS.v_max, LIMITS.a_max,
                        rest_rad=np.where(t > 0, math.pi, 0.0))
    assert report.limited_s == 0.0  # the follower never fell back to its trapezoid


def test_worst_swing_bounds_the_closed_form_and_beats_the_plain_shaper(strategy, paper_linear):
    modes = paper_linear.modal_set()
    large, w_s = strategy.shaper_for(math.pi), modes[0].omega
    omegas = [w_s * f for f in (0.95, 1.0, 1.05)]
    worst = worst_swing(large.taps, 0.01, math.pi, omegas)
    assert worst == pytest.approx(large.meta["worst"], rel=1e-9)
    # R = (|I₊| + |I₋|)/2 from shaping.turns' own path integral is at most the worst |I±|
    residuals = [turn_residual(large.taps, 0.01, math.pi, w) for w in omegas]
    assert max(residuals) <= worst * (1 + 1e-9)
    plain = design(modes, 0.01, 0.15)
    assert worst < 0.1 * min(turn_residual(plain.taps, 0.01, math.pi, w) for w in omegas)


def test_torsion_is_zvdd_robust(strategy, paper_linear):
    modes = paper_linear.modal_set()
    w_t = modes[1].omega
    large, plain = strategy.shaper_for(math.pi), strategy.shaper_for(10 * DEG)
    band = w_t * np.array([0.95, 1.0, 1.05])
    assert large.sensitivity(w_t)[0] < 1e-5  # the linear zero (within the LP's tolerance)
    assert np.max(large.sensitivity(band)) < 0.25 * np.max(plain.sensitivity(band))


def test_180_degrees_with_true_frequencies_5_percent_off(paper, strategy):
    """The nonlinear model on belts whose cables make every frequency ±5 % off."""
    for f in (0.95, 1.05):
        belt = paper.replace(cable_lengths_m=tuple(lc / f**2 for lc in paper.cable_lengths_m))
        res = run_targets(belt, strategy, [(0.0, math.pi)], 12.0)
        m = move_settle(res, math.pi, window_from_s=strategy.shaper_for(math.pi).duration_s)
        assert m.torsion_pkpk_deg <= 1.0 and m.twist_pkpk_deg <= 1.0
        plain = move_settle(run_targets(belt, single(strategy.shapers[0]), [(0.0, math.pi)],
                                        12.0), math.pi, window_from_s=5.0)
        assert plain.torsion_pkpk_deg > 3.0  # the plain shaper alone is far off there


def test_too_few_taps_and_bad_moves_are_named(paper_linear):
    modes = paper_linear.modal_set()
    with pytest.raises(ValueError, match="allow more taps"):
        design_minimax(modes, 0.01, 61, math.pi, LIMITS)
    with pytest.raises(ValueError, match="move_rad"):
        design_minimax(modes, 0.01, 501, 7.0, LIMITS)


def test_limited_ticks_count_the_followers_fallbacks(strategy):
    from flyingbelt.moves.sweeps import limited_ticks

    move = [(0.0, math.pi)]
    assert limited_ticks(strategy, move, 8.0) == 0
    assert limited_ticks(single(strategy.shapers[0]), move, 8.0) > 0  # H2's first tap: a jump
