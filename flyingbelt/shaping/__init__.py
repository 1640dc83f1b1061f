"""Input shaping: conditions, time-optimal (LP) and H2-optimal (QP) synthesis, classic shapers,
the ``Shaper`` object and coefficient files.

The entry point is ``design(modes, ts_s, s_f)`` (Algorithm 1 of the paper).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import classic
from flyingbelt.shaping.shaper import Shaper, ShaperStream
from flyingbelt.shaping.synthesis import (
    MAX_DESIGN_TAPS,
    InfeasibleShaperError,
    ShaperWarning,
    h2_optimal,
    time_optimal,
)
from flyingbelt.shaping.threads import one_blas_thread

__all__ = ["PAPER_OMEGAS", "InfeasibleShaperError", "Shaper", "ShaperStream", "ShaperWarning",
           "classic_shaper", "default_shaper", "design", "design_over_bands",
           "design_time_optimal", "paper_modes", "smoothed_length"]


def smoothed_length(n_min: int, s_f: float) -> int:
    """n = n_min + round(s_f · n_min) (the paper's mapping; round half to even, as Python)."""
    if not (isinstance(s_f, (int, float)) and math.isfinite(s_f) and 0 <= s_f <= 1):
        raise ValueError(f"s_f must be in [0, 1], got {s_f!r}")
    return n_min + round(s_f * n_min)


def design_time_optimal(modes: ModalSet, ts_s: float, max_taps: int = MAX_DESIGN_TAPS
                        ) -> Shaper:
    """The shortest nonnegative shaper meeting every mode's conditions (the LP)."""
    check_separation(modes)
    n_min, taps = time_optimal(modes, ts_s, max_taps)
    return Shaper(taps, ts_s, modes, "time_optimal", 0.0, n_min)


#: Modes closer than this (relative) make the conditions numerically dependent.
MIN_MODE_SEPARATION = 5e-3


def check_separation(modes: ModalSet) -> None:
    """Nearly equal modes (like the belt's two swings, 0.06 % apart) make the constraint rows
    nearly dependent: merge them into one mode, whose ZVD conditions cover both."""
    for a, b in zip(modes, list(modes)[1:], strict=False):
        if b.omega - a.omega < MIN_MODE_SEPARATION * b.omega:
            raise ValueError(
                f"modes {a.name or a.omega} ({a.omega:.5g} rad/s) and {b.name or b.omega} "
                f"({b.omega:.5g} rad/s) are only {100 * (b.omega / a.omega - 1):.3g} % apart "
                f"(< {100 * MIN_MODE_SEPARATION:g} %): merge them into one mode "
                "(LinearModel.modal_set() does), a robust shaper at one covers both")


#: Residual the band-robust design allows anywhere in a mode's band (as the EI shapers do).
BAND_LEVEL = 0.05


def _band_excess(shaper: Shaper, modes: ModalSet, level: float) -> list[int]:
    """Indices of the banded modes where V exceeds ``level`` somewhere in the band."""
    bad = []
    for i, m in enumerate(modes):
        if m.band is not None:
            grid = np.linspace(m.band[0], m.band[1], 41)
            if np.max(shaper.sensitivity(grid, m.xi)) > level:
                bad.append(i)
    return bad


def design_over_bands(modes: ModalSet, ts_s: float, s_f: float, level: float = BAND_LEVEL,
                      max_taps: int = MAX_DESIGN_TAPS) -> Shaper:
    """Robust over each mode's uncertainty band: the shortest robustness order per mode (from
    its own order up to ZVDD) whose shaper keeps V <= ``level`` across the band, checked by
    evaluating V on the band. Raises ``ValueError`` if even ZVDD cannot."""
    orders = [m.order for m in modes]
    while True:
        plain = ModalSet(tuple(Mode(m.omega, m.xi, m.name, None, o)
                               for m, o in zip(modes, orders, strict=True)))
        shaper = design(plain, ts_s, s_f, max_taps)
        bad = _band_excess(shaper, modes, level)
        if not bad:
            return Shaper(shaper.taps, ts_s, plain, "h2_bands", shaper.s_f, shaper.n_min)
        for i in bad:
            if orders[i] >= 2:
                m = modes[i]
                raise ValueError(
                    f"the band {m.band[0]:.4g}..{m.band[1]:.4g} rad/s of mode {m.name} is too "
                    f"wide to keep the residual below {level:g} even with ZVDD; measure the "
                    "mode again (more trials, a longer record)")
            orders[i] += 1


def design(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
           max_taps: int = MAX_DESIGN_TAPS, use_bands: bool = False) -> Shaper:
    """Algorithm 1: n_min by the LP, then the H2-optimal shaper of n_min + round(s_f n_min) taps.
    With ``use_bands``, robust over the modes' uncertainty bands (``design_over_bands``)."""
    smoothed_length(1, s_f)  # validates s_f before any solving
    if use_bands:
        return design_over_bands(modes, ts_s, s_f, max_taps=max_taps)
    check_separation(modes)
    with one_blas_thread():
        return _design(modes, ts_s, s_f, max_taps)


def _design(modes: ModalSet, ts_s: float, s_f: float, max_taps: int) -> Shaper:
    n_min, to_taps = time_optimal(modes, ts_s, max_taps)
    n = smoothed_length(n_min, s_f)
    if n > max_taps:
        raise InfeasibleShaperError(f"n = {n} taps exceeds the limit max_taps = {max_taps}")
    try:
        taps = h2_optimal(modes, ts_s, n)
    except InfeasibleShaperError:
        # At (or near) n_min the feasible set can be a sliver that the QP solvers cannot
        # resolve to 1e-9; the time-optimal vertex is feasible there and is used instead.
        taps = np.concatenate([to_taps, np.zeros(n - n_min)])
        warnings.warn(ShaperWarning(
            f"the H2 QP at n = {n} taps did not converge; using the time-optimal shaper "
            "(raise s_f for a smoother one)"), stacklevel=3)
    return Shaper(taps, ts_s, modes, "h2", float(s_f), n_min)


#: The paper's modes (Table "Model parameters") with 1 % damping, Ts = 10 ms and s_f = 0.15:
#: the firmware's built-in default shaper.
PAPER_OMEGAS = (2.58, 3.55)


def paper_modes(xi: float = 0.01) -> ModalSet:
    return ModalSet.from_arrays(PAPER_OMEGAS, xi, ["swing", "torsion"])


def default_shaper() -> Shaper:
    return design(paper_modes(), 0.01, 0.15)


def classic_shaper(name: str, omega_rad_s: float, xi: float = 0.0, ts_s: float | None = None
                   ) -> Shaper | tuple[np.ndarray, np.ndarray]:
    """A classic shaper: (amplitudes, times) when ``ts_s`` is None, else digitized taps."""
    a, t = classic.continuous(name, omega_rad_s, xi)
    if ts_s is None:
        return a, t
    return Shaper(classic.digitize(a, t, ts_s), ts_s, ModalSet.from_arrays([omega_rad_s], xi),
                  name)
