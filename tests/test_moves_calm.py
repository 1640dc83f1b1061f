"""The calm class: the least deflection while turning that still settles every move by 5.4 s,
checked on the nonlinear model through the stepper model (the design only sees the turn model)."""

import math

import numpy as np
import pytest
from point_to_point import (
    check_180_degrees,
    check_every_size,
    check_true_frequencies_5_percent_off,
)

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.moves.calm import TAIL_STRIDE, CalmSpec, _low_rank, design_calm
from flyingbelt.moves.deflection import participations
from flyingbelt.moves.minimax import Limits
from flyingbelt.moves.strategy import CALM_EDGE, move_aware_calm
from flyingbelt.moves.sweeps import deflection_models
from flyingbelt.moves.trust_region import descend
from flyingbelt.moves.turn_deflection import TurnDeflection
from flyingbelt.planning import shaped_reference, stepper
from flyingbelt.shaping.turns import design_for_turns
from flyingbelt.units import DEG

LIMITS = Limits(180 * DEG, 720 * DEG)


@pytest.fixture(scope="module")
def weights(paper_linear):
    return participations(paper_linear, paper_linear.modal_set())


@pytest.fixture(scope="module")
def strategy(paper_linear, weights):
    return move_aware_calm(paper_linear.modal_set(), weights=weights)


@pytest.fixture(scope="module")
def large(strategy):
    return strategy.shaper_for(math.pi)


def test_it_is_5_4_s_long_and_within_the_stages_limits(large):
    h = large.taps
    assert large.n == 541 and large.duration_s <= 5.4
    assert np.all(h >= 0) and h.sum() == pytest.approx(1.0, abs=1e-12)
    steps = np.concatenate([[0.0], h, [0.0]]) * math.pi  # a 180° move: rad per tick
    assert np.max(steps) / 0.01 <= LIMITS.v_max * LIMITS.v_margin(0.01) * (1 + 1e-9)
    assert np.max(np.abs(np.diff(steps))) / 0.01**2 <= LIMITS.a_max * (1 + 1e-9)
    for move in (math.pi, 120 * DEG, 50 * DEG):
        t, ref = shaped_reference(large, move, 8.0)
        _, report = stepper(t, ref, LIMITS.v_max, LIMITS.a_max,
                            rest_rad=np.where(t > 0, move, 0.0))
        assert report.limited_s == 0.0, move


def test_180_degrees_settles_by_5_4_s_100x_below_constant_velocity(paper, strategy):
    check_180_degrees(paper, strategy)


def test_every_size_settles_small_ones_as_soon_as_h2(paper, strategy):
    assert strategy.edges_rad == (CALM_EDGE,) and CALM_EDGE == 45 * DEG
    check_every_size(paper, strategy, (2, 30, 45), (50, 75, 105, 135, 165))


def test_180_degrees_with_true_frequencies_5_percent_off(paper, strategy):
    check_true_frequencies_5_percent_off(paper, strategy)


def test_its_large_turns_deflect_the_belt_less_than_through_h2_turns(paper, paper_linear,
                                                                     weights, large):
    """On the nonlinear model over 12 s from the move's start: the mean square of α − ε2 (what
    the class minimises, each large turn relative to its size) ≤ 0.9× h2_turns's for 90°, 150°
    and 180°, and 180°'s peak ≤ 0.85× h2_turns's (the looser bound at −5 % lowers it); the
    design's turn model is within 0.1°."""
    turns = design_for_turns(paper_linear.modal_set(), 0.01, 0.15, math.pi, 0.02)
    ours = {d: deflection_models(paper, large, d * DEG, weights) for d in (90, 150, 180)}
    theirs = {d: deflection_models(paper, turns, d * DEG, weights)["nonlinear"] for d in ours}
    for d in ours:
        assert np.mean(ours[d]["nonlinear"] ** 2) <= 0.9 * np.mean(theirs[d] ** 2), d
    assert np.max(np.abs(ours[180]["nonlinear"])) <= 0.85 * np.max(np.abs(theirs[180]))
    assert np.max(np.abs(ours[180]["turn"] - ours[180]["nonlinear"])) <= 0.1 * DEG


def test_counting_every_large_turn_lowers_their_deflection(paper, paper_linear, weights, large):
    """The class's energy, Σ_j (D/D_j)²·‖y_j‖² over its turns of 90°..180°, on the nonlinear
    model: lower than for the same class designed on the 180° turn alone."""
    alone, _ = design_calm(paper_linear.modal_set(), 0.01, LIMITS,
                           CalmSpec(energy_moves_rad=(math.pi,)), weights)

    def energy(shaper):
        return sum((math.pi / d) ** 2
                   * np.sum(deflection_models(paper, shaper, d, weights)["nonlinear"] ** 2)
                   for d in CalmSpec().energy_moves_rad)

    assert energy(large) <= 0.99 * energy(alone)


def test_a_free_tail_is_rank_two_per_mode(paper_linear, weights, large):
    modes = paper_linear.modal_set()
    turn = TurnDeflection(modes, 0.01, large.n, 12.0, weights)
    y, jac = turn.jacobian(large.taps, math.pi)
    tail_j, tail_o = jac[large.n:], (y - jac @ large.taps)[large.n:]
    u, c, c0 = _low_rank(tail_j, tail_o)
    assert u.shape[1] == 2 * len(modes)
    x = np.random.default_rng(1).uniform(0, 2e-3, large.n)
    exact = (tail_j @ x + tail_o)[::TAIL_STRIDE]
    assert np.max(np.abs(u @ (c @ x + c0) - exact)) <= 1e-9 * np.max(np.abs(exact))


def test_the_spec_and_the_length_are_checked(paper_linear):
    with pytest.raises(ValueError, match="settle bounds"):
        CalmSpec(settle_rad=0.0)
    with pytest.raises(ValueError, match="factors"):
        CalmSpec(factors=(0.95, 1.0))
    with pytest.raises(ValueError, match="per factor"):
        CalmSpec(settle_off_rad=(0.4 * DEG,))
    with pytest.raises(ValueError, match="moves"):
        CalmSpec(moves_rad=())
    with pytest.raises(ValueError, match="energy's moves"):
        CalmSpec(energy_moves_rad=(100 * DEG,))
    with pytest.raises(ValueError, match="allow more taps"):
        design_calm(paper_linear.modal_set(), 0.01, LIMITS, CalmSpec(n_taps=81))


def test_scaled_modes_keep_everything_but_the_frequency():
    modes = ModalSet((Mode(2.0, 0.01, "swing"), Mode(3.0, 0.0, "torsion", order=2)))
    out = modes.scaled(1.05)
    assert out.omega == pytest.approx([2.1, 3.15])
    assert [(m.xi, m.name, m.order) for m in out] == [(0.01, "swing", 1), (0.0, "torsion", 2)]
    for bad in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="factor"):
            modes.scaled(bad)


def test_descend_takes_only_steps_that_lower_the_merit():
    """min (x − 3)² from 0: each step goes to the minimiser within the region, or is refused."""
    merit = lambda x: float((x[0] - 3.0) ** 2)  # noqa: E731
    tried = []

    def solve(x, r):
        tried.append(r)
        return np.array([min(3.0, x[0] + r)]) if len(tried) != 2 else np.array([-5.0])

    x = descend(solve, merit, np.array([0.0]), 1.0, 4.0, 20)
    assert x[0] == pytest.approx(3.0)
    assert tried[:4] == [1.0, 1.5, 0.75, 1.125]  # grows by half, halves on the refused step
