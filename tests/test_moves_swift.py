"""The swift class: every move settles, 180° within the paper's 5.4 s, on all of the stage's
acceleration (the follower tracks a smooth reference whose whole-step rounding is not)."""

import math

import control
import numpy as np
import pytest
from point_to_point import (
    check_180_degrees,
    check_every_size,
    check_true_frequencies_5_percent_off,
)

from flyingbelt.moves.minimax import QUANTISED_A_MARGIN, Limits, Swift, design_minimax
from flyingbelt.moves.strategy import SWIFT, SWIFT_TAPS, move_aware_swift
from flyingbelt.moves.swing import swing_integrals
from flyingbelt.planning import shaped_reference, stepper
from flyingbelt.units import DEG

LIMITS = Limits(180 * DEG, 720 * DEG)
STEP_RAD = 2 * math.pi / LIMITS.steps_per_rev


@pytest.fixture(scope="module")
def strategy(paper_linear):
    return move_aware_swift(paper_linear.modal_set())


@pytest.fixture(scope="module")
def large(strategy):
    return strategy.shaper_for(math.pi)


def _per_tick(large, move_rad):
    """The smooth reference's speed [steps/tick] and its change [steps/tick²] for a move."""
    ref = move_rad / STEP_RAD * np.concatenate([[0.0], np.cumsum(large.taps), [1.0]])
    v = np.diff(ref)
    return ref, v, np.diff(np.concatenate([[0.0], v]))


def test_it_uses_all_of_the_acceleration_and_never_more(large):
    assert large.n == SWIFT_TAPS and large.duration_s <= 5.4
    assert np.all(large.taps >= 0) and large.taps.sum() == pytest.approx(1.0, abs=1e-12)
    ref, v, dv = _per_tick(large, math.pi)
    a_steps = LIMITS.a_max * 0.01**2 / STEP_RAD  # 2 steps per tick²
    assert np.max(v) <= LIMITS.v_margin(0.01) * LIMITS.v_max * 0.01 / STEP_RAD + 1e-9
    assert np.max(np.abs(dv)) <= a_steps * (1 + 1e-9)
    # more than the whole-step margin would allow (1 step per tick²): it needs the follower's
    # quantised tracking, and the rounded reference does break the limit somewhere
    assert np.max(np.abs(dv)) > 1.9 > LIMITS.a_margin(0.01) * a_steps
    rounded = np.diff(np.round(ref), 2)
    assert np.max(np.abs(rounded)) > a_steps


def test_the_follower_tracks_it_without_falling_back(large):
    for move in (math.pi, 150 * DEG, 97 * DEG):
        t, ref = shaped_reference(large, move, 8.0)
        _, report = stepper(t, ref, LIMITS.v_max, LIMITS.a_max,
                            rest_rad=np.where(t > 0, move, 0.0))
        assert report.limited_s == 0.0, move
        assert report.max_lag_rad <= STEP_RAD  # within a whole step of the rounded reference
    # without the quantised rule the rounding breaks the limit and the stage falls behind
    t, ref = shaped_reference(large, math.pi, 8.0)
    _, strict = stepper(t, ref, LIMITS.v_max, LIMITS.a_max, mode="follow_rounded",
                        rest_rad=np.where(t > 0, math.pi, 0.0))
    assert strict.limited_s > 0.1 and strict.max_lag_rad > 1 * DEG


def test_the_boards_float32_filter_keeps_it_tracked(strategy):
    """The board's own arithmetic (float32 router, float32 speed) from several start angles:
    its rounding moves the smooth reference's second difference by ~5e-4 steps, which the
    design's 1 % acceleration margin absorbs."""
    from flyingbelt.device.board_model import BoardModel

    for start in (-170.0, -97.3, 0.0, 33.3, 121.7):
        board = BoardModel(strategy)
        board.run(np.full(700, start))  # settle on the start angle (a jump: falls back)
        before = board.limited
        board.run(np.full(700, start + 180.0))
        assert board.limited == before, start


def test_worst_is_over_the_class_moves_and_the_band(large, paper_linear):
    w_s = paper_linear.modal_set()[0].omega
    worst = max(abs(v) for f in SWIFT.moves for fac in (0.95, 1.0, 1.05)
                for v in swing_integrals(large.taps, 0.01, f * math.pi, fac * w_s))
    assert worst == pytest.approx(large.meta["worst"], rel=1e-9)
    assert large.meta["swift"] == SWIFT


def test_the_twist_on_the_way_stays_within_its_bound(large, paper_linear):
    """python-control's response of the torsion mode (its deflection y = α − z) to the
    piecewise-linear rotor path: a second derivation of the LP's Toeplitz rows."""
    w_t = paper_linear.modal_set()[1].omega
    t = np.arange(0.0, 6.0, 0.001)
    alpha = np.interp(t, 0.01 * np.arange(large.n + 1),
                      math.pi * np.concatenate([[0.0], np.cumsum(large.taps)]))
    y = control.forced_response(control.tf([1.0, 0.0, 0.0], [1.0, 0.0, w_t**2]), T=t,
                                U=alpha).outputs
    peak = float(np.max(np.abs(y)))
    assert peak <= SWIFT.twist_max_rad * 1.01
    assert peak > 0.9 * SWIFT.twist_max_rad  # the bound is what holds it


def test_torsion_is_zvdd(large, paper_linear):
    w_t = paper_linear.modal_set()[1].omega
    band = w_t * np.array([0.95, 1.05])
    assert large.sensitivity(w_t)[0] < 1e-5
    assert np.max(large.sensitivity(band)) < 0.01  # a double zero: second order in the error


def test_180_degrees_settles_in_5_4_s_100x_below_constant_velocity(paper, strategy):
    check_180_degrees(paper, strategy)


def test_every_size_settles_small_ones_as_soon_as_h2(paper, strategy):
    check_every_size(paper, strategy, (2, 30, 45), (75, 120, 150, 170))


def test_180_degrees_with_true_frequencies_5_percent_off(paper, strategy):
    check_true_frequencies_5_percent_off(paper, strategy)


def test_the_margin_and_the_spec_are_checked():
    assert 0.99 <= QUANTISED_A_MARGIN < 1.0
    with pytest.raises(ValueError, match="fractions"):
        Swift(moves=(0.5, 1.2))
    with pytest.raises(ValueError, match="fractions"):
        Swift(moves=())
    with pytest.raises(ValueError, match="positive"):
        Swift(twist_max_rad=0.0)
    with pytest.raises(ValueError, match="'follow', 'follow_rounded' or 'chase'"):
        stepper(np.arange(3) * 0.01, np.zeros(3), LIMITS.v_max, LIMITS.a_max, mode="trapezoid")


def test_too_short_a_swift_class_is_refused(paper_linear):
    with pytest.raises(ValueError, match="allow more taps"):
        design_minimax(paper_linear.modal_set(), 0.01, 81, math.pi, LIMITS, swift=SWIFT)
