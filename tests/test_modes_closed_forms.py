"""The linear model against closed forms: the simple pendulum and the trifilar pendulum."""

import math

import numpy as np
import pytest

from flyingbelt.model.linear import damp, linearize
from flyingbelt.params import BeltParams


def test_parallel_cables_swing_is_a_simple_pendulum():
    # r1 = r2 and c2 = 0: the cables stay parallel and the belt translates: ω² = g / l exactly
    p = BeltParams(r1_m=0.2, r2_m=0.2, c2_m=0.0, cable_lengths_m=(1.2, 1.2, 1.2))
    swings = [m.omega for m in linearize(p).modes if m.name.startswith("swing")]
    assert len(swings) == 2
    np.testing.assert_allclose(swings, math.sqrt(9.81 / 1.2), rtol=1e-9)


@pytest.mark.parametrize(("r1", "r2", "length"), [(0.32, 0.15, 1.5), (0.2, 0.2, 1.0),
                                                   (0.1, 0.3, 2.0)])
def test_torsion_is_the_trifilar_pendulum(r1, r2, length):
    # c2 = 0: ω² = m g r1 r2 / (h J_z), h the vertical drop of the cables
    p = BeltParams(r1_m=r1, r2_m=r2, c2_m=0.0, cable_lengths_m=(length,) * 3)
    h = math.sqrt(length**2 - (r1 - r2) ** 2)
    expected = math.sqrt(p.m2_kg * p.g_m_s2 * r1 * r2 / (h * p.J2_kgm2[2]))
    torsion = [m.omega for m in linearize(p).modes if m.name == "torsion"]
    assert torsion == pytest.approx([expected], rel=1e-9)


def test_paper_belt_torsion_near_trifilar_with_offset_com(paper_linear, paper):
    # the CoM offset adds m c2² to the polar inertia about O2; the estimate is within 1 %
    j = paper.J2_kgm2[2] + paper.m2_kg * paper.c2_m**2
    est = math.sqrt(paper.m2_kg * paper.g_m_s2 * paper.r1_m * paper.r2_m / (paper.drop_m * j))
    torsion = next(m for m in paper_linear.modes if m.name == "torsion")
    assert torsion.omega == pytest.approx(est, rel=0.01)


def test_control_damp_agrees_with_the_eigenproblem(paper_linear):
    from_damp = [w for w, _ in damp(paper_linear)]
    np.testing.assert_allclose(from_damp, [m.omega for m in paper_linear.modes], rtol=1e-9)


def test_dc_gain_is_rigid_rotation(paper_linear):
    # turning the rotor and waiting turns the belt with it: ε2/α = 1, (α − ε2)/α = 0
    g = paper_linear.sys.dcgain().ravel()
    assert g[0] == pytest.approx(1.0, abs=1e-9)
    assert g[2] == pytest.approx(0.0, abs=1e-9)
