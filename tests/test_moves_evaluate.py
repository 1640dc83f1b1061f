"""Moves on the nonlinear model: the router's reference against the planning module's, and the
settle time of cases whose answer is known."""

import math

import numpy as np
import pytest

from flyingbelt.modes import ModalSet
from flyingbelt.moves import single
from flyingbelt.moves.evaluate import reference, settle_move, step_targets
from flyingbelt.moves.strategy import MoveStrategy
from flyingbelt.planning import shaped_reference
from flyingbelt.scenarios import Scenario
from flyingbelt.shaping import design
from flyingbelt.units import DEG


def _shifted(shaper, factor=1.1):
    return ModalSet(tuple(type(m)(factor * m.omega, m.xi, m.name) for m in shaper.modes))


@pytest.fixture(scope="module")
def h2(paper_linear):
    return design(paper_linear.modal_set(), 0.01, 0.15)


def test_a_routed_step_is_the_planning_modules_shaped_step(h2):
    t, want = shaped_reference(h2, math.pi, 10.0)
    got = reference(single(h2), t, step_targets(t, [(0.0, math.pi)]), Scenario())
    assert np.allclose(got, want, atol=1e-12)
    # two classes, the step above the edge: the large class alone shapes it
    other = design(_shifted(h2), 0.01, 0.15)
    two = MoveStrategy((other, h2), (90 * DEG,))
    assert np.allclose(reference(two, t, step_targets(t, [(0.0, math.pi)]), Scenario()), want,
                       atol=1e-12)


def test_small_move_settles_within_the_shaper_and_constant_velocity_never(paper, h2):
    m = settle_move(paper, single(h2), 10 * DEG, t_end_s=12.0)
    # a 10° H2 move leaves ~0.02° (the swing's residual is O(D²)): settled once it arrives,
    # within 0.5° of the target before the shaper's last taps (and never after its end)
    assert 0.5 < m.settle_s <= h2.duration_s + 0.02
    assert m.torsion_pkpk_deg < 0.1
    cv = settle_move(paper, "constant_velocity", 10 * DEG, t_end_s=12.0)
    assert cv.settle_s == math.inf  # the undamped belt rings for ever after a velocity step
    with pytest.raises(ValueError, match="non-zero"):
        settle_move(paper, single(h2), 0.0)
