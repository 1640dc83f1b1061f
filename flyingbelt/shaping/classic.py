"""Classic shapers as data: one function and one table row each. A function takes the frequency
[Hz] and damping ratio and returns (amplitudes, times [s]).

ZV, MZV and ZVD are Klipper's definitions (``klippy/extras/shaper_defs.py`` of Klipper3d/klipper,
as at commit 0d1445a7; unchanged since the file appeared in 2020) and agree with them to 1e-15;
ZVDD is the next in the ZV/ZVD family (binomial amplitudes in K).

The EI family (EI, 2- and 3-hump EI, V_tol = 5 %) is Singhose's: at ζ = 0 the closed forms
below (as in Klipper's shaper_defs.py of 2020–21, which scales them by powers of
K = e^{−ζπ/√(1−ζ²)} for ζ > 0 — exact only at the design frequency: at ζ = 0.1 the humps
reach about 3.3 % instead of 5 % and the zeros rise to 0.7–2.6 %). Here, for ζ > 0 the EI
conditions are solved exactly (``flyingbelt.shaping.ei_exact``): the humps reach V_tol
exactly and the zeros are exactly 0. (Klipper's current shaper_defs.py fits Singhose's damped
solutions with polynomials in ζ instead.)
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import numpy as np

from flyingbelt.shaping import ei_exact

V_TOL = 0.05  # the EI shapers' tolerated residual vibration (5 %)


def _k(xi: float, frac: float = 1.0) -> float:
    return math.exp(-frac * xi * math.pi / math.sqrt(1.0 - xi * xi))


def _td(f_hz: float, xi: float) -> float:
    return 1.0 / (f_hz * math.sqrt(1.0 - xi * xi))


def zv(f_hz: float, xi: float):
    k, td = _k(xi), _td(f_hz, xi)
    return [1.0, k], [0.0, 0.5 * td]


def zvd(f_hz: float, xi: float):
    k, td = _k(xi), _td(f_hz, xi)
    return [1.0, 2 * k, k * k], [0.0, 0.5 * td, td]


def zvdd(f_hz: float, xi: float):
    k, td = _k(xi), _td(f_hz, xi)
    return [1.0, 3 * k, 3 * k * k, k**3], [0.0, 0.5 * td, td, 1.5 * td]


def mzv(f_hz: float, xi: float):
    k, td = _k(xi, 0.75), _td(f_hz, xi)
    a1 = 1.0 - 1.0 / math.sqrt(2.0)
    return [a1, (math.sqrt(2.0) - 1.0) * k, a1 * k * k], [0.0, 0.375 * td, 0.75 * td]


def ei_scaled(f_hz: float, xi: float):
    """Undamped EI, scaled by powers of K for ζ > 0 (exact only at ζ = 0)."""
    k, td = _k(xi), _td(f_hz, xi)
    a1 = 0.25 * (1.0 + V_TOL)
    return [a1, 0.5 * (1.0 - V_TOL) * k, a1 * k * k], [0.0, 0.5 * td, td]


def ei2_scaled(f_hz: float, xi: float):
    """Undamped two-hump EI, scaled by powers of K for ζ > 0 (exact only at ζ = 0)."""
    k, td = _k(xi), _td(f_hz, xi)
    v2 = V_TOL**2
    x = (v2 * (math.sqrt(1.0 - v2) + 1.0)) ** (1.0 / 3.0)
    a1 = (3.0 * x * x + 2.0 * x + 3.0 * v2) / (16.0 * x)
    a2 = (0.5 - a1) * k
    return [a1, a2, a2 * k, a1 * k**3], [0.0, 0.5 * td, td, 1.5 * td]


def ei3_scaled(f_hz: float, xi: float):
    """Undamped three-hump EI, scaled by powers of K for ζ > 0 (exact only at ζ = 0)."""
    k, td = _k(xi), _td(f_hz, xi)
    k2 = k * k
    a1 = 0.0625 * (1.0 + 3.0 * V_TOL + 2.0 * math.sqrt(2.0 * (V_TOL + 1.0) * V_TOL))
    a2 = 0.25 * (1.0 - V_TOL) * k
    a3 = (0.5 * (1.0 + V_TOL) - 2.0 * a1) * k2
    return [a1, a2, a3, a2 * k2, a1 * k2 * k2], [0.0, 0.5 * td, td, 1.5 * td, 2.0 * td]


def _exact(scaled: Callable, humps: int) -> Callable:
    """The exact EI shaper of ``humps`` humps: the closed form at ζ = 0, solved for ζ > 0."""
    @functools.cache
    def unit(xi: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(amplitudes, times in damped periods): the solution does not depend on ω."""
        a, tau, _ = ei_exact.solve(humps, xi, V_TOL, lambda z: _in_periods(scaled(1.0, z), z))
        return tuple(a), tuple(tau)

    def shaper(f_hz: float, xi: float):
        if xi == 0:
            return scaled(f_hz, 0.0)
        a, tau = unit(float(xi))
        return list(a), [x * _td(f_hz, xi) for x in tau]
    shaper.__doc__ = f"{humps}-hump EI, exact for any damping ratio."
    return shaper


def _in_periods(shaper: tuple[list[float], list[float]], xi: float):
    """(amplitudes, times in damped periods) of a shaper designed at 1 Hz."""
    a, t = shaper
    return a, [x / _td(1.0, xi) for x in t]


ei = _exact(ei_scaled, 1)
ei2 = _exact(ei2_scaled, 2)
ei3 = _exact(ei3_scaled, 3)


#: name → (function, description); adding a shaper = one function + one row
SHAPERS: dict[str, tuple[Callable, str]] = {
    "zv": (zv, "zero vibration, 2 impulses"),
    "mzv": (mzv, "modified ZV, 3 impulses over 3/4 period"),
    "zvd": (zvd, "ZV and zero derivative, 3 impulses"),
    "zvdd": (zvdd, "ZV and two zero derivatives, 4 impulses"),
    "ei": (ei, "extra-insensitive, 5 % tolerance"),
    "2hump_ei": (ei2, "two-hump EI"),
    "3hump_ei": (ei3, "three-hump EI"),
}


def continuous(name: str, omega_rad_s: float, xi: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """(amplitudes summing to 1, times [s]) of the named classic shaper at ω [rad/s]."""
    if name not in SHAPERS:
        raise ValueError(f"unknown shaper {name!r}; known: {', '.join(SHAPERS)}")
    if not omega_rad_s > 0:
        raise ValueError(f"omega must be > 0 rad/s, got {omega_rad_s}")
    if not 0 <= xi < 1:
        raise ValueError(f"xi must be in [0, 1), got {xi}")
    a, t = SHAPERS[name][0](omega_rad_s / (2 * math.pi), xi)
    a = np.asarray(a, float)
    return a / a.sum(), np.asarray(t, float)


def digitize(amplitudes: np.ndarray, times_s: np.ndarray, ts_s: float) -> np.ndarray:
    """Taps on the Ts grid: each impulse split between its two neighbouring samples so that
    the sum and the first moment (the delay) are kept."""
    n = math.floor(times_s[-1] / ts_s + 1e-9) + 2
    taps = np.zeros(n)
    for a, t in zip(amplitudes, times_s, strict=True):
        x = t / ts_s
        i = math.floor(x + 1e-12)
        frac = x - i
        taps[i] += a * (1.0 - frac)
        if frac > 1e-12:
            taps[i + 1] += a * frac
    return np.trim_zeros(taps, "b")
