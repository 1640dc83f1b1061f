"""The sympy model's frequencies against the independent minimal-coordinate derivation."""

import numpy as np
import pytest

from flyingbelt.model.independent import frequencies
from flyingbelt.model.linear import linearize
from flyingbelt.params import BeltParams
from flyingbelt.units import DEG

BELTS = [
    BeltParams(),
    BeltParams(kappa_rad=37 * DEG, c2_m=0.03, J2_kgm2=(0.002, 0.0025, 0.004)),
    BeltParams(cable_lengths_m=(1.2, 1.3, 1.25), r1_m=0.25, r2_m=0.18, c2_m=0.01,
               kappa_rad=-80 * DEG),
]


@pytest.mark.parametrize("belt", BELTS, ids=["paper", "offset-buckle", "unequal-cables"])
def test_frequencies_agree_to_1e6(belt):
    ours = np.array([m.omega for m in linearize(belt).modes])
    theirs = frequencies(belt)
    np.testing.assert_allclose(ours, theirs, rtol=1e-6)
