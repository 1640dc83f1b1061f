"""The point-to-point goals, checked the same way for every strategy that claims them: on the
nonlinear model through the stepper model, 20 s runs (``moves.evaluate``)."""

import math

from flyingbelt.moves.evaluate import run_targets, settle_move
from flyingbelt.moves.settle import move_settle
from flyingbelt.units import DEG

PAPER_TRANSIT_S = 5.4  # the paper's own H2 transit: 180° must settle by then


def check_180_degrees(paper, strategy) -> None:
    """180° settles by 5.4 s, ≥ 100× below constant velocity, its twist within 0.5°."""
    cv = settle_move(paper, "constant_velocity", math.pi)
    m = settle_move(paper, strategy, math.pi)
    assert m.settle_s <= PAPER_TRANSIT_S + 1e-9
    assert m.torsion_pkpk_deg * 100 <= cv.torsion_pkpk_deg
    assert m.twist_pkpk_deg <= 0.5


def check_every_size(paper, strategy, small_deg, large_deg) -> None:
    """Moves of ``small_deg`` settle within the plain H2 shaper's length, ``large_deg`` by 5.4 s."""
    h2_end = strategy.shapers[0].duration_s
    for deg in small_deg:
        assert settle_move(paper, strategy, deg * DEG).settle_s <= h2_end + 1e-9, deg
    for deg in large_deg:
        assert settle_move(paper, strategy, deg * DEG).settle_s <= PAPER_TRANSIT_S + 1e-9, deg


def check_true_frequencies_5_percent_off(paper, strategy) -> None:
    """180° on belts whose frequencies are ±5 % off leaves ≤ 1° of α − ε2 and of twist."""
    for f in (0.95, 1.05):
        belt = paper.replace(cable_lengths_m=tuple(lc / f**2 for lc in paper.cable_lengths_m))
        res = run_targets(belt, strategy, [(0.0, math.pi)], 14.0)
        m = move_settle(res, math.pi, window_from_s=PAPER_TRANSIT_S)
        assert m.torsion_pkpk_deg <= 1.0 and m.twist_pkpk_deg <= 1.0, f
