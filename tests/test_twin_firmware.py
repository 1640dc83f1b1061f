"""The twin's board and belt: the firmware build moves the stage as BoardModel does, and the
whole path (limiter → shaper → follower → nonlinear model) agrees with ``moves.evaluate``,
which derives the same motion another way (the planning module's stepper model on the float64
reference)."""

import math

import numpy as np
import pytest

from flyingbelt.moves.evaluate import run_targets
from flyingbelt.moves.strategy import move_aware
from flyingbelt.twin.belt import simulate_belt, stage_motion
from flyingbelt.twin.firmware import run_board, stage_angle
from flyingbelt.twin.strategies import build, check_names
from flyingbelt.units import DEG


@pytest.fixture(scope="module")
def modes(paper_linear):
    return paper_linear.modal_set()


def _visitors(n, seed):
    """Targets within ±100° (no whole turn to re-base), jumping and drifting as a tracker's."""
    rng = np.random.default_rng(seed)
    hold = np.repeat(rng.uniform(-100, 100, n // 150 + 1), 150)[:n]
    return (hold + np.cumsum(rng.normal(0, 0.2, n))).clip(-100, 100) * DEG


@pytest.mark.parametrize("name", ["h2", "move_aware"])
def test_a_turn_through_the_twin_is_the_same_turn_through_moves_evaluate(paper, modes, name):
    strategy = move_aware(modes) if name == "move_aware" else build(name, modes)
    t_end, move = 10.0, -120 * DEG
    targets = np.where(np.arange(round(t_end / 0.01)) * 0.01 >= 1.0, move, 0.0)
    motor, _ = run_board(strategy, targets)
    res, _ = simulate_belt(paper, stage_angle(motor))
    ref = run_targets(paper, strategy, [(1.0 - 0.005, move)], t_end)
    # the stage ends on the target's whole step, and the belt moves as moves.evaluate says
    assert motor[-1] == round(move / (2 * math.pi) * 10_000)
    n = min(res.t.size, ref.t.size)
    tors, tors_ref = res.torsion_error[:n], ref.torsion_error[:n]
    assert np.max(np.abs(tors - tors_ref)) < 0.1 * DEG
    assert np.max(np.abs(tors)) > 1 * DEG  # a turn that really swings the belt


def test_the_stage_moves_linearly_between_tick_ends():
    alpha = np.array([0.01, 0.03, 0.03])
    m = stage_motion(alpha)
    a = m(np.array([0.0, 0.005, 0.01, 0.015, 0.02, 0.03]))[0]
    assert np.allclose(a, [0.0, 0.005, 0.01, 0.02, 0.03, 0.03])


def test_unknown_names_are_refused():
    with pytest.raises(ValueError, match="unknown strategy 'fast'"):
        check_names(["h2", "fast"])
    with pytest.raises(ValueError, match="unknown board 'real'"):
        run_board(build("none", None), np.zeros(3), board="real")


@pytest.mark.parametrize("name", ["h2", "move_aware"])
def test_the_virtual_board_moves_the_stage_as_the_board_model(modes, name):
    strategy = move_aware(modes) if name == "move_aware" else build(name, modes)
    targets = _visitors(1500, seed=8)
    real, what = run_board(strategy, targets, board="virtual")
    model, _ = run_board(strategy, targets, board="model")
    assert what == "virtual board"
    assert np.array_equal(real, model)
    if name == "move_aware":  # the large class really ran
        jumps = np.abs(np.diff(targets))
        assert np.any(jumps > strategy.edges_rad[0])
