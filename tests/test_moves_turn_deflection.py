"""α − ε2 during a large turn with the swing about its dragged rest point, against the linear map
(small moves), the belt's geometry, finite differences and the nonlinear model."""

import math

import numpy as np
import pytest

from flyingbelt.model.linear import turn_geometry
from flyingbelt.moves.deflection import deflection_matrix, participations
from flyingbelt.moves.sweeps import deflection_models
from flyingbelt.moves.turn_deflection import TurnDeflection, swing_residual_pkpk
from flyingbelt.shaping import design
from flyingbelt.units import DEG

TS = 0.01
WINDOW = 12.0


@pytest.fixture(scope="module")
def h2(paper_linear):
    return design(paper_linear.modal_set(), TS, 0.15)


@pytest.fixture(scope="module")
def weights(paper_linear):
    return participations(paper_linear, paper_linear.modal_set())


def test_a_small_move_deflects_as_the_linear_map(paper_linear, h2, weights):
    modes = paper_linear.modal_set()
    turn = TurnDeflection(modes, TS, h2.n, WINDOW, weights)
    linear = deflection_matrix(modes, TS, h2.n, WINDOW, weights) @ h2.taps
    d = 1e-4
    # the swing term is c·Im(e^{−iα}·Y*(e^{iα} − 1)) = c·Y*α + O(α²)
    assert np.max(np.abs(turn(h2.taps, d) / d - linear)) < 1e-3 * np.max(np.abs(linear))
    big = turn(h2.taps, math.pi) / math.pi
    assert np.max(np.abs(big - linear)) > 0.1 * np.max(np.abs(linear))  # not so for 180°


def test_the_swing_weighs_as_the_com_offset_over_the_buckle_radius(paper, weights):
    rho, r_buckle = turn_geometry(paper)  # the model's geometry, not the fit
    assert weights[0] == pytest.approx(rho / r_buckle, rel=0.01)


def test_the_jacobian_matches_finite_differences(paper_linear, weights):
    modes = paper_linear.modal_set()
    rng = np.random.default_rng(3)
    taps = rng.uniform(0.5, 1.5, 60)
    taps /= taps.sum()
    turn = TurnDeflection(modes, TS, taps.size, 6.0, weights)
    y, jac = turn.jacobian(taps, 2.5)
    assert np.array_equal(y, turn(taps, 2.5))
    for j in (0, 17, 59):
        dh = np.zeros(taps.size)
        dh[j] = 1e-6
        fd = (turn(taps + dh, 2.5) - turn(taps - dh, 2.5)) / 2e-6
        np.testing.assert_allclose(jac[:, j], fd, atol=1e-7 * np.max(np.abs(fd)))


def test_it_predicts_the_swing_h2_leaves_after_180_degrees(paper, h2, weights):
    """The linear theory's shaper leaves ~7° pk-pk after a 180° turn on the nonlinear model;
    the linear map says nothing is left, this model says nearly all of it."""
    y = deflection_models(paper, h2, math.pi, weights, WINDOW)
    sim, turn, linear = y["nonlinear"], y["turn"], y["linear"]
    assert sim.size == turn.size == linear.size == round(WINDOW / TS)
    tail = slice(round(6.0 / TS), sim.size)  # the move is over (H2 is 4.6 s long)
    assert np.ptp(sim[tail]) > 5 * DEG
    assert np.ptp(linear[tail]) < 0.01 * DEG
    assert np.ptp(turn[tail]) == pytest.approx(np.ptp(sim[tail]), rel=0.1)
    assert np.max(np.abs(turn - sim)) < 0.5 * np.max(np.abs(linear - sim))


def test_the_swing_left_after_a_move_has_a_closed_form(paper_linear, h2, weights):
    """The model's tail after the move (undamped swing, torsion cancelled) against
    c·|I₊ − e^{2iD}·Ī₋|: the phase between I₊ and I₋ decides what reaches α − ε2."""
    modes = paper_linear.modal_set()
    turn = TurnDeflection(modes, TS, h2.n, 16.0, weights)
    torsion_only = TurnDeflection(modes[1:], TS, h2.n, 16.0, weights[1:])
    rng = np.random.default_rng(5)
    other = rng.uniform(0.0, 1.0, h2.n) * h2.taps  # a shaper that cancels nothing in particular
    other /= other.sum()
    for taps in (h2.taps, other):
        for move in (30 * DEG, 100 * DEG, 170 * DEG):
            tail = turn(taps, move)[round(8.0 / TS):]
            torsion = np.ptp(torsion_only(taps, move)[round(8.0 / TS):])
            closed = swing_residual_pkpk(taps, TS, move, modes[0].omega, weights[0])
            assert np.ptp(tail) == pytest.approx(closed, abs=torsion + 1e-4 * closed)


def test_bad_inputs_are_refused(paper_linear):
    modes = paper_linear.modal_set()
    with pytest.raises(ValueError, match="shorter than the shaper"):
        TurnDeflection(modes, TS, 700, 5.0)
    with pytest.raises(ValueError, match="one finite weight per mode"):
        TurnDeflection(modes, TS, 100, 5.0, (0.2, math.nan))
    turn = TurnDeflection(modes, TS, 100, 5.0)
    with pytest.raises(ValueError, match="need 100 taps"):
        turn(np.ones(99) / 99, 1.0)
