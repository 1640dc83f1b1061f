"""The cvxpy statement of the paper's LP and QP (``flyingbelt.shaping_reference``, notebook
04) against the fast solver (``flyingbelt.shaping``): same n_min, same H2 taps, and its taps
meet the package's own (independently written) condition rows."""

from __future__ import annotations

import numpy as np
import pytest

from flyingbelt import shaping_reference as ref
from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import design, design_time_optimal, paper_modes
from flyingbelt.shaping.conditions import residuals

TS = 0.01
CASES = {
    "paper, ZVD, xi 0.01": paper_modes(xi=0.01),
    "ZV + ZVDD, mixed damping": ModalSet((Mode(2.58, 0.0, "a", order=0),
                                          Mode(3.55, 0.05, "b", order=2))),
    "one slow ZVDD mode": ModalSet((Mode(1.2, 0.02, "a", order=2),)),
    "three modes": ModalSet((Mode(2.0, 0.01, "a"), Mode(5.0, 0.0, "b", order=0),
                             Mode(9.1, 0.03, "c"))),
}


def _meets(taps: np.ndarray, modes: ModalSet) -> None:
    assert abs(np.sum(taps) - 1) < 1e-9 and np.min(taps) > -1e-9
    worst = max(np.max(r) for r in residuals(taps, TS, modes).values())
    assert worst < 1e-9, worst


@pytest.mark.parametrize("name", CASES)
def test_the_lp_finds_the_fast_solvers_n_min(name):
    modes = CASES[name]
    n_min, taps = ref.time_optimal(modes, TS)
    assert n_min == design_time_optimal(modes, TS).n_min
    assert taps.shape == (n_min,)
    _meets(taps, modes)
    assert ref.feasible_taps(modes, TS, n_min - 1) is None


@pytest.mark.parametrize("name", CASES)
def test_the_qp_gives_the_fast_solvers_taps(name):
    modes = CASES[name]
    fast = design(modes, TS, 0.15)
    h = ref.h2_optimal(modes, TS, fast.n)
    _meets(h, modes)
    assert np.allclose(h, fast.taps, rtol=1e-6, atol=1e-9), np.max(np.abs(h - fast.taps))


def test_the_lp_taps_on_the_papers_case_are_the_fast_solvers():
    modes = paper_modes(xi=0.01)
    _, taps = ref.time_optimal(modes, TS)
    assert np.allclose(taps, design_time_optimal(modes, TS).taps, rtol=1e-6, atol=1e-9)


def test_no_shaper_within_the_limit_is_a_clear_error():
    with pytest.raises(ValueError, match="no shaper of up to 8 taps"):
        ref.time_optimal(paper_modes(xi=0.01), TS, max_taps=8)
