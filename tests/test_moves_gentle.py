"""The gentle class: the least deflection while turning, half the turn by 2.7 s, the swing of
every large move bounded, within what the stage can follow."""

import math

import numpy as np
import pytest

from flyingbelt.cli import main
from flyingbelt.moves.deflection import participations
from flyingbelt.moves.evaluate import step_targets
from flyingbelt.moves.gentle import GentleSpec, design_gentle
from flyingbelt.moves.minimax import Limits
from flyingbelt.moves.strategy import move_aware_gentle, single
from flyingbelt.params import PAPER_TOML
from flyingbelt.planning import shaped_reference, stepper
from flyingbelt.shaping.turns import design_for_turns, turn_residual
from flyingbelt.units import DEG

LIMITS = Limits(180 * DEG, 720 * DEG)
SPEC = GentleSpec()


@pytest.fixture(scope="module")
def strategy(paper_linear):
    modes = paper_linear.modal_set()
    return move_aware_gentle(modes, weights=participations(paper_linear, modes))


def test_the_class_meets_its_linear_conditions_and_the_stage_follows_it(strategy, paper_linear):
    large = strategy.shaper_for(math.pi)
    assert large.n == SPEC.n_taps and strategy.shaper_for(30 * DEG).kind != large.kind
    assert np.all(large.taps >= 0) and large.taps.sum() == pytest.approx(1.0, abs=1e-12)
    torsion = paper_linear.modal_set()[1].omega
    assert large.sensitivity(torsion)[0] < 1e-5  # the torsion's zero
    assert np.sum(large.taps[: round(SPEC.half_s / 0.01)]) >= 0.5 - 1e-9  # half-way by 2.7 s
    t, ref = shaped_reference(large, math.pi, 9.0)
    _, report = stepper(t, ref, LIMITS.v_max, LIMITS.a_max,
                        rest_rad=np.where(t > 0, math.pi, 0.0))
    assert report.limited_s == 0.0  # the follower never fell back to its trapezoid


def test_every_large_move_leaves_a_bounded_swing(strategy, paper_linear):
    large, w_s = strategy.shaper_for(math.pi), paper_linear.modal_set()[0].omega
    # shaping.turns' path integral: R = (|I₊| + |I₋|)/2 ≤ max |I±| ≤ ε / cos(π/8)
    worst = max(turn_residual(large.taps, 0.01, d, w_s * f) for d in SPEC.moves_rad
                for f in SPEC.factors)
    assert worst <= SPEC.eps / math.cos(math.pi / 8) * (1 + 1e-6)
    assert worst == pytest.approx(large.meta["worst"], rel=0.5)


def test_it_turns_half_a_second_sooner_than_h2_turns_with_less_deflection(strategy,
                                                                          paper_linear):
    modes = paper_linear.modal_set()
    gentle, turns = strategy, single(design_for_turns(modes, 0.01, 0.15, math.pi, 0.02))
    t = np.arange(0.0, 12.0, 0.01)
    targets = step_targets(t, [(0.0, math.pi)])
    out = {}
    for name, s in (("gentle", gentle), ("turns", turns)):
        ref = s.filter(targets, initial=0.0)
        y = paper_linear.step(t, ref)["torsion_error"]  # the full linear model, not the matrix
        half = t[np.searchsorted(ref, math.pi / 2)]
        out[name] = (np.sqrt(np.mean(y**2)), np.max(np.abs(y)), half)
    assert out["gentle"][2] <= out["turns"][2] - 0.4
    assert out["gentle"][0] < out["turns"][0] and out["gentle"][1] < 0.8 * out["turns"][1]


def test_impossible_specs_are_refused(paper_linear):
    modes = paper_linear.modal_set()
    with pytest.raises(ValueError, match="cannot meet the torsion's conditions, half the move"):
        design_gentle(modes, 0.01, LIMITS, GentleSpec(half_s=0.5))
    with pytest.raises(ValueError, match="needs more than 101 taps"):
        design_gentle(modes, 0.01, LIMITS, GentleSpec(n_taps=101, half_s=1.5))
    with pytest.raises(ValueError, match="eps > 0"):
        GentleSpec(eps=0.0)
    with pytest.raises(ValueError, match="moves must be in"):
        GentleSpec(moves_rad=(math.radians(400),))


def test_a_belt_file_goes_with_the_gentle_strategy_only(capsys):
    assert main(["design", "--strategy", "h2", "--omega", "2.58", "3.55", "--belt",
                 str(PAPER_TOML)]) != 0
    assert "--strategy move_aware_gentle only" in capsys.readouterr().err
