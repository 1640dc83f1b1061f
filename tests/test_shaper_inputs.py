"""Invalid design input gets an error that names the quantity (or the limit)."""

import pytest

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import InfeasibleShaperError, design, paper_modes


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"omega": 0.0}, "omega must be"), ({"omega": -2.0}, "omega must be"),
    ({"omega": 2.0, "xi": 1.0}, r"xi must be in \[0, 1\)"),
    ({"omega": 2.0, "xi": -0.1}, "xi must be"), ({"omega": float("nan")}, "omega"),
    ({"omega": 2.0, "order": 3}, "order must be"),
])
def test_bad_modes(kwargs, match):
    with pytest.raises(ValueError, match=match):
        Mode(**kwargs)


def test_duplicate_modes():
    with pytest.raises(ValueError, match="duplicate modes"):
        ModalSet((Mode(2.0, 0.01), Mode(2.0, 0.01)))


@pytest.mark.parametrize("s_f", [-0.1, 1.3, float("nan")])
def test_bad_smoothing_factor(s_f):
    with pytest.raises(ValueError, match=r"s_f must be in \[0, 1\]"):
        design(paper_modes(), 0.01, s_f)


@pytest.mark.parametrize("ts", [0.885, 1.0, 0.0, -0.01])
def test_bad_sampling_period(ts):
    # half the shortest period at 3.55 rad/s is 0.885 s
    with pytest.raises(ValueError, match="Ts"):
        design(paper_modes(), ts, 0.15)


def test_length_limit_is_named():
    with pytest.raises(InfeasibleShaperError, match="max_taps = 100"):
        design(paper_modes(), 0.01, 0.15, max_taps=100)
    with pytest.raises(InfeasibleShaperError, match="max_taps = 300"):
        design(paper_modes(), 0.01, 0.15, max_taps=300)  # above the bound, below n_min


def test_band_mode():
    with pytest.raises(ValueError, match="band"):
        Mode(2.0, 0.0, "x", band=(2.1, 2.5))


def test_nearly_equal_modes_are_refused_with_advice():
    from flyingbelt.modes import ModalSet

    close = ModalSet.from_arrays([2.574, 2.5756, 3.73], 0.0, ["swing x", "swing y", "torsion"])
    with pytest.raises(ValueError, match=r"swing x .* and swing y .* 0\.0622 % apart.*merge"):
        design(close, 0.01, 0.15)
