import numpy as np
import pytest

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import design


def test_wide_band_raises_the_order_until_the_band_is_covered():
    band = (2.3, 3.7)  # ±23 % around 3 rad/s: more than ZVD's ±14 %
    ms = ModalSet((Mode(3.0, 0.0, "m", band=band),))
    plain = design(ms, 0.01, 0.15)
    robust = design(ms, 0.01, 0.15, use_bands=True)
    grid = np.linspace(*band, 200)
    assert np.max(plain.sensitivity(grid)) > 0.05
    assert np.max(robust.sensitivity(grid)) <= 0.05
    assert robust.modes[0].order == 2 and robust.duration_s > plain.duration_s


def test_too_wide_band_is_refused_with_advice():
    ms = ModalSet((Mode(3.0, 0.0, "m", band=(1.8, 4.2)),))
    with pytest.raises(ValueError, match=r"too wide.*measure the mode again"):
        design(ms, 0.01, 0.15, use_bands=True)
