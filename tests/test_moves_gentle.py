"""The gentle class: the least deflection while turning, half the turn by 2.7 s, the swing of
every large move bounded, within what the stage can follow."""

import math

import numpy as np
import pytest

from flyingbelt.cli import main
from flyingbelt.moves.deflection import participations
from flyingbelt.moves.evaluate import run_targets, settle_move, step_targets
from flyingbelt.moves.gentle import WINDOW_S, GentleSpec, design_gentle
from flyingbelt.moves.minimax import Limits
from flyingbelt.moves.strategy import (
    MoveStrategy,
    followable_move_rad,
    move_aware_gentle,
    single,
)
from flyingbelt.moves.sweeps import deflection_models
from flyingbelt.moves.swing import swing_integrals
from flyingbelt.moves.turn_deflection import (
    TurnDeflection,
    swing_residual_pkpk,
    swing_size_pkpk,
)
from flyingbelt.params import PAPER_TOML
from flyingbelt.planning import shaped_reference, stepper
from flyingbelt.shaping import Shaper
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
    assert large.n == SPEC.n_taps and strategy.shaper_for(20 * DEG).kind != large.kind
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


def test_what_reaches_the_buckle_is_bounded_and_every_large_move_settles(strategy, paper,
                                                                         paper_linear):
    large, modes = strategy.shaper_for(math.pi), paper_linear.modal_set()
    c_swing = participations(paper_linear, modes)[0]
    across = max(swing_residual_pkpk(large.taps, 0.01, d, modes[0].omega * f, c_swing)
                 for d in SPEC.moves_rad for f in SPEC.factors)
    assert across <= SPEC.residual_rad / math.cos(math.pi / 8) * (1 + 1e-6)
    for move in (90 * DEG, math.pi):  # the nonlinear model, through the stepper model
        assert math.isfinite(settle_move(paper, strategy, move).settle_s), f"{move / DEG}°"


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
    assert out["gentle"][0] < out["turns"][0] and out["gentle"][1] < 0.9 * out["turns"][1]


def test_h2_takes_the_moves_the_stage_follows_through_it_exactly(strategy):
    """The edge: the largest move whose staircase through H2 the follower tracks exactly."""
    small, edge = strategy.shapers[0], strategy.edges_rad[0]
    assert edge == pytest.approx(followable_move_rad(small, LIMITS.v_max, LIMITS.a_max))
    assert 15 * DEG < edge < 35 * DEG
    for move, fell_back in ((edge, False), (1.5 * edge, True)):  # whole steps hide 10 %
        t, ref = shaped_reference(small, move, 6.0)
        _, report = stepper(t, ref, LIMITS.v_max, LIMITS.a_max,
                            rest_rad=np.where(t > 0, move, 0.0))
        assert (report.limited_s > 0) == fell_back, f"{move / DEG:.1f}°"


def test_a_move_that_starts_while_the_largest_turns_keeps_the_stages_limits(strategy):
    """A 180° turn, then 60.5° more at any time during it: the follower never falls back to
    its trapezoid (a quarter of the acceleration is kept for the second move). Turning back
    instead, the shaped reference still keeps the acceleration (the follower may fall back
    where the sum overshoots the new target at speed: it must be able to stop there)."""
    t = np.arange(0.0, 16.0, 0.01)
    for when in np.arange(0.25, 7.0, 0.25):
        for second in (60.5 * DEG, -60.5 * DEG):
            targets = step_targets(t, [(0.0, math.pi), (when, math.pi + second)])
            ref = strategy.filter(targets, initial=0.0)
            accel = np.max(np.abs(np.diff(ref, 2))) / 0.01**2
            assert accel <= LIMITS.a_max, f"{second / DEG:+.1f}° at {when} s"
            if second > 0:
                _, report = stepper(t, ref, LIMITS.v_max, LIMITS.a_max, rest_rad=targets)
                assert report.limited_s == 0.0, f"the second move at {when} s"


def test_on_the_nonlinear_model_it_turns_gentler_than_h2_turns(strategy, paper, paper_linear):
    """The design's model of the turn (the swing about its dragged rest point) against the
    nonlinear belt through the stepper model (the linear map misses it by more than 1°), and
    the peak against h2_turns's."""
    modes = paper_linear.modal_set()
    y = deflection_models(paper, strategy.shaper_for(math.pi), math.pi,
                          participations(paper_linear, modes))
    assert np.max(np.abs(y["turn"] - y["nonlinear"])) < 0.3 * DEG
    assert np.max(np.abs(y["linear"] - y["nonlinear"])) > 1.0 * DEG  # the linear map misses it
    turns = single(design_for_turns(modes, 0.01, 0.15, math.pi, 0.02))
    res = run_targets(paper, turns, [(0.0, math.pi)], 12.0)
    turns_peak = np.max(np.abs(res.torsion_error - res.torsion_error[0]))
    assert np.max(np.abs(y["nonlinear"])) < 0.85 * turns_peak


def test_a_later_turn_shows_the_swing_the_class_leaves_along_the_radius(strategy, paper,
                                                                        paper_linear):
    """After 120° through the class the nonlinear belt shows what the closed form says reaches
    the buckle (0.3° pk-pk); a slow turn on to the angle where the swing lies across the
    radius then shows all of it, c_s·(|I₊| + |I₋|) (1.2°): the swing kept its direction in
    the room. The slow turn (a 15 s Hann window) adds almost none of its own."""
    modes, large = paper_linear.modal_set(), strategy.shaper_for(math.pi)
    w_s, c_swing, move = modes[0].omega, participations(paper_linear, modes)[0], 120 * DEG
    i_plus, i_minus = swing_integrals(large.taps, 0.01, move, w_s)
    across = np.angle(-i_plus / np.conj(i_minus)) / 2  # e^{2iα'} = −I₊/Ī₋ (mod π)
    beta = (across - move + math.pi / 2) % math.pi - math.pi / 2
    slow = np.hanning(1502)[1:-1]
    slow = Shaper(slow / slow.sum(), 0.01, None, "slow")
    seen = swing_residual_pkpk(large.taps, 0.01, move, w_s, c_swing)
    size = swing_size_pkpk(large.taps, 0.01, move, w_s, c_swing)
    assert size > 3 * seen
    assert swing_size_pkpk(slow.taps, 0.01, abs(beta), w_s, c_swing) < 0.05 * size
    both = MoveStrategy((slow, large), (100 * DEG,), "class then slow")
    res = run_targets(paper, both, [(0.0, move), (14.0, move + beta)], 36.0)
    y = res.torsion_error - res.torsion_error[0]
    assert np.ptp(y[800:1400]) == pytest.approx(seen, abs=0.05 * DEG)  # 8–14 s: from rest
    assert np.ptp(y[3000:3600]) == pytest.approx(size, rel=0.1)  # 30–36 s: after the turn


def test_bounding_the_swings_size_bounds_it_in_any_orientation(paper_linear):
    """``residual_any_orientation``: the swing's size c_s·(|I₊| + |I₋|) within the bound for
    each of the class's moves; the default bound (what a move from rest shows) leaves more."""
    modes = paper_linear.modal_set()
    weights = participations(paper_linear, modes)
    base = dict(moves_rad=(90 * DEG, 180 * DEG), factors=(1.0,), iters=25)
    w_s, c_swing = modes[0].omega, weights[0]
    sizes = {}
    for name, any_orientation in (("from rest", False), ("any", True)):
        spec = GentleSpec(residual_any_orientation=any_orientation, **base)
        h, _ = design_gentle(modes, 0.01, LIMITS, spec, weights)
        sizes[name] = max(swing_size_pkpk(h.taps, 0.01, d, w_s, c_swing) for d in spec.moves_rad)
    assert sizes["any"] <= SPEC.residual_rad / math.cos(math.pi / 8) * (1 + 1e-6)
    assert sizes["from rest"] > 1.2 * sizes["any"]


def test_a_looser_bound_off_the_nominal_belt_turns_it_gentler(strategy, paper_linear):
    """The swing's residual bounded by 1.2° at ±5 % instead of 0.8°: the nominal belt's 180°
    turn deflects less (the turn model's peak), and each frequency keeps its own bound."""
    modes = paper_linear.modal_set()
    weights = participations(paper_linear, modes)
    spec = GentleSpec(residual_off_rad=math.radians(1.2))
    loose, _ = design_gentle(modes, 0.01, LIMITS, spec, weights)
    turn = TurnDeflection(modes, 0.01, SPEC.n_taps, WINDOW_S, weights)
    peak = {name: np.max(np.abs(turn(h.taps, math.pi)))
            for name, h in (("default", strategy.shaper_for(math.pi)), ("loose", loose))}
    assert peak["loose"] < 0.95 * peak["default"]
    c_swing, bounds = weights[0], {f: spec.residual_at(f) for f in spec.factors}
    assert bounds[1.0] == SPEC.residual_rad < bounds[1.05] == bounds[0.95]
    for f, bound in bounds.items():
        across = max(swing_residual_pkpk(loose.taps, 0.01, d, modes[0].omega * f, c_swing)
                     for d in spec.moves_rad)
        assert across <= bound / math.cos(math.pi / 8) * (1 + 1e-6), f


def faced_s(shaper: Shaper, move_rad: float) -> float:
    """When the stage, through the follower, is within 5° of a step of ``move_rad`` for good."""
    t, ref = shaped_reference(shaper, move_rad, 9.0)
    motion, _ = stepper(t, ref, LIMITS.v_max, LIMITS.a_max,
                        rest_rad=np.where(t > 0, move_rad, 0.0))
    off = np.abs(motion(t)[0] - move_rad) > 5 * DEG
    return float(t[np.flatnonzero(off)[-1] + 1])


def test_a_facing_time_brings_a_large_move_within_5_degrees_by_then(paper_linear):
    """``facing_s``: the stage is within 5° of a 180° step by 5.0 s (two ticks later at most:
    the reference runs a tick behind its target, the follower a tick behind the reference),
    where the class without it is not; both are half-way by 2.7 s."""
    modes = paper_linear.modal_set()
    weights = participations(paper_linear, modes)
    base = dict(moves_rad=(90 * DEG, 180 * DEG), factors=(1.0,), iters=25)
    faced = {}
    for facing_s in (None, 5.0):
        h, _ = design_gentle(modes, 0.01, LIMITS, GentleSpec(facing_s=facing_s, **base), weights)
        assert np.sum(h.taps[: round(SPEC.half_s / 0.01)]) >= 0.5 - 1e-9
        faced[facing_s] = faced_s(h, math.pi)
    assert faced[5.0] <= 5.0 + 0.02 + 1e-9
    assert faced[None] > 5.2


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
    with pytest.raises(ValueError, match="accel_share must be in"):
        GentleSpec(accel_share=1.5)
    with pytest.raises(ValueError, match="residual_off_rad must be > 0"):
        GentleSpec(residual_off_rad=0.0)
    with pytest.raises(ValueError, match=r"facing_s must be after half_s \(2.7 s\)"):
        GentleSpec(facing_s=2.0)
    # 175° in 1 s: faster than 180°/s
    with pytest.raises(ValueError, match=r"within 5° of its end by 1\.0 s"):
        design_gentle(modes, 0.01, LIMITS, GentleSpec(half_s=0.9, facing_s=1.0))
    assert GentleSpec().share == pytest.approx(0.75)  # 60° alongside 180°


def test_a_belt_file_goes_with_the_gentle_strategy_only(capsys):
    assert main(["design", "--strategy", "h2", "--omega", "2.58", "3.55", "--belt",
                 str(PAPER_TOML)]) != 0
    assert "--strategy move_aware_gentle only" in capsys.readouterr().err
