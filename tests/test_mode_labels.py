"""The swing modes' names against their shapes: "along buckle" is the swing whose CoM moves
along the line from the belt's centre to its buckle, "across buckle" the one at right angles.

The oracle is computed here, not by the package's naming code: the generalized eigenvectors of
the reduced matrices, mapped back to the belt's coordinates, give the CoM's horizontal motion
(translation plus the rotation's share, through the ZYX rotation) and the buckle's direction
from the equilibrium's own geometry.
"""

import math

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.spatial.transform import Rotation

from flyingbelt.model.linear import linearize


def _com(params, q):
    return q[:3] + Rotation.from_euler("ZYX", q[3:6]).apply([params.c2_m, 0.0, 0.0])


def swing_directions(params, lin):
    """{ω: angle [deg] between the CoM's horizontal motion and the centre→buckle line}, for
    every mode whose CoM moves (the swings), by a small finite displacement along the shape."""
    w2, phi = sla.eigh(lin.K_r, lin.M_r)
    q0 = lin.eq.q
    rot = Rotation.from_euler("ZYX", q0[3:6])
    buckle = (rot.apply([params.r2_m, 0.0, 0.0]))[:2]
    out = {}
    for k in range(len(w2)):
        dq = lin.N @ phi[:, k]
        dq *= 1e-5 / np.max(np.abs(dq))
        d = (_com(params, q0 + dq) - _com(params, q0 - dq))[:2]
        yaw_share = params.J2_kgm2[2] * dq[3] ** 2
        if params.m2_kg * (d @ d) / 4 < yaw_share:
            continue  # the torsion: the belt turns, its CoM barely moves
        cos = abs(d @ buckle) / (np.linalg.norm(d) * np.linalg.norm(buckle))
        out[float(math.sqrt(w2[k]))] = math.degrees(math.acos(min(1.0, cos)))
    return out


@pytest.mark.parametrize(("kappa_deg", "c2_m"), [(0.0, 0.015), (0.0, 0.08), (40.0, 0.015),
                                                 (40.0, 0.04)])
def test_swing_names_match_their_shapes(paper, kappa_deg, c2_m):
    belt = paper.replace(kappa_rad=math.radians(kappa_deg), c2_m=c2_m)
    lin = linearize(belt)
    angles = swing_directions(belt, lin)
    assert len(angles) == 2
    for omega, angle in angles.items():
        mode = min(lin.modes, key=lambda m: abs(m.omega - omega))
        assert mode.omega == pytest.approx(omega, rel=1e-9)
        # κ = 0 is mirror symmetric: exactly 0° / 90°; otherwise the pair turns by up to ~20°
        expected = "swing along buckle" if angle < 45 else "swing across buckle"
        assert mode.name == expected, (omega, angle)
        assert min(angle, 90 - angle) <= (1e-6 if kappa_deg == 0 else 30), angle
    assert {m.name for m in lin.modes} == {"swing along buckle", "swing across buckle",
                                          "torsion"}
