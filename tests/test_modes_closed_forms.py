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


def trifilar_with_offset_com(p) -> float:
    """ω² = m g r1 r2 / (h (Jz + m c2²)): the CoM offset adds m c2² to the polar inertia."""
    h = math.sqrt(p.cable_lengths_m[0] ** 2 - (p.r1_m - p.r2_m) ** 2)  # equal cables
    return math.sqrt(p.m2_kg * p.g_m_s2 * p.r1_m * p.r2_m / (h * (p.J2_kgm2[2]
                                                                   + p.m2_kg * p.c2_m**2)))


def test_paper_belt_torsion_near_trifilar_with_offset_com(paper_linear, paper):
    # 3.7329 rad/s by the formula, 3.7333 by the model: the offset CoM's swing coupling
    torsion = next(m for m in paper_linear.modes if m.name == "torsion")
    assert torsion.omega == pytest.approx(trifilar_with_offset_com(paper), rel=3e-4)


# The paper's Table (Goubej et al. 2026): nutation (swing) 2.58 rad/s, torsion 3.55 rad/s.
PAPER_SWING, PAPER_TORSION = 2.58, 3.55


def test_frequencies_against_the_papers_table(paper_linear, paper):
    swings = sorted(m.omega for m in paper_linear.modes if m.name.startswith("swing"))
    assert len(swings) == 2
    for w in swings:  # the paper's one swing is our nearly degenerate pair
        assert w == pytest.approx(PAPER_SWING, rel=3e-3)
    # the torsion is +5.2 % above the paper, and the independent trifilar formula on the same
    # table says the same: the difference is in the paper's table, not tuned away here
    torsion = next(m.omega for m in paper_linear.modes if m.name == "torsion")
    expected = trifilar_with_offset_com(paper) / PAPER_TORSION - 1
    assert 0.05 <= expected <= 0.055
    assert torsion / PAPER_TORSION - 1 == pytest.approx(expected, abs=5e-4)


def test_control_damp_agrees_with_the_eigenproblem(paper_linear):
    from_damp = [w for w, _ in damp(paper_linear)]
    np.testing.assert_allclose(from_damp, [m.omega for m in paper_linear.modes], rtol=1e-9)


def test_dc_gain_is_rigid_rotation(paper_linear):
    # turning the rotor and waiting turns the belt with it: ε2/α = 1 and no tilt, ϑ2/α = 0
    # ((α − ε2)/α = 1 − ε2/α by construction of the output, so it is not checked apart)
    g = paper_linear.sys.dcgain().ravel()
    assert g[0] == pytest.approx(1.0, abs=1e-9)
    assert g[1] == pytest.approx(0.0, abs=1e-9)
    # the same at κ = 40°, where the buckle is not under a cable and ε2 rests off zero
    g = linearize(BeltParams(kappa_rad=math.radians(40))).sys.dcgain().ravel()
    assert g[0] == pytest.approx(1.0, abs=1e-9)
    assert g[1] == pytest.approx(0.0, abs=1e-9)
