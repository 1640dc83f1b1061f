"""Extra-insensitive (EI) shapers solved exactly for any damping ratio ζ (after Singhose,
Porter, Tuttle and Singer, "Vibration reduction using multi-hump input shapers", 1997).

An EI shaper with ``humps`` = 1, 2 or 3 has humps + 2 impulses. At fixed ζ its residual
V(ω) = e^{−ζω t_n} |Σ A_j e^{σ(ω) t_j}| (σ = ζω + iω√(1 − ζ²), Σ A_j = 1) must be

* 0 at humps + 1 frequencies (the zeros: C = S = 0 there),
* exactly V_tol at the humps' peaks, where also ∂V/∂ω = 0 (tangency),

with the design frequency ω0 at the middle hump (1 and 3 humps) or the middle zero (2 humps).
Unknowns: the amplitudes, the times t_1..t_n (t_0 = 0) and every zero and hump frequency
but ω0: 4·humps + 3 of them for as many equations, solved by ``scipy.optimize.root`` from the
undamped solution scaled by powers of K (exact at ζ = 0 only), continued in ζ if needed.
At ζ = 0 the closed forms are returned unchanged (they are Singhose's exactly).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.optimize import root

#: Above this, a continuation in ζ is used (the scaled start is too far from the solution).
_DIRECT_XI = 0.15
_TOL = 1e-12


def _pattern(humps: int) -> list[str]:
    """Zeros ('z') and humps ('p') from low to high frequency; ω0 is the middle one."""
    return ["z", "p"] * humps + ["z"]


def _split(x: np.ndarray, humps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(amplitudes, times in damped periods, free frequencies / ω0) from the unknowns."""
    k = humps + 2
    a = x[:k]
    tau = np.concatenate([[0.0], x[k:2 * k - 1]])
    return a, tau, x[2 * k - 1:]


def _frequencies(free: np.ndarray, humps: int) -> np.ndarray:
    """All zero and hump frequencies / ω0 in order, ω0 (= 1) at the middle."""
    mid = humps  # the index of ω0 in the 2·humps + 1 frequencies
    return np.concatenate([free[:mid], [1.0], free[mid:]])


def _g(a: np.ndarray, tau: np.ndarray, nu: float, c: complex) -> tuple[complex, complex]:
    """G = Σ a_j e^{ν c (τ_j − τ_n)} (|G| = V) and dG/dν, with c = 2π(ζ/√(1 − ζ²) + i)."""
    d = tau - tau[-1]
    e = a * np.exp(nu * c * d)
    return complex(e.sum()), complex((e * c * d).sum())


def _equations(x: np.ndarray, humps: int, xi: float, v_tol: float) -> np.ndarray:
    a, tau, free = _split(x, humps)
    c = 2 * math.pi * complex(xi / math.sqrt(1 - xi * xi), 1.0)
    out = [a.sum() - 1.0]
    for kind, nu in zip(_pattern(humps), _frequencies(free, humps), strict=True):
        g, dg = _g(a, tau, nu, c)
        if kind == "z":
            out += [g.real, g.imag]
        else:
            out += [abs(g) ** 2 - v_tol**2, (g.conjugate() * dg).real]
    return np.array(out)


def _extrema(a: np.ndarray, tau: np.ndarray, xi: float, humps: int) -> np.ndarray:
    """The zero and hump frequencies / ω0 of a shaper near the EI pattern, read off its V on a
    grid (local minima and maxima around ω0): the starting point of the solve."""
    nu = np.linspace(0.2, 2.0, 3601)
    c = 2 * math.pi * complex(xi / math.sqrt(1 - xi * xi), 1.0)
    v = np.abs(np.exp(np.multiply.outer(nu * c, tau - tau[-1])) @ a)
    inner = np.flatnonzero(((v[1:-1] < v[:-2]) & (v[1:-1] <= v[2:]))
                           | ((v[1:-1] > v[:-2]) & (v[1:-1] >= v[2:]))) + 1
    inner = inner[v[inner] < 0.5]  # the stop band, not the side lobes
    freqs = nu[inner]
    want = 2 * humps + 1
    if freqs.size < want:
        raise ValueError(f"the starting shaper has {freqs.size} extrema, {want} expected")
    mid = int(np.argmin(np.abs(freqs - 1.0)))
    lo = mid - humps
    return np.delete(freqs[lo:lo + want], humps)


def _check(x: np.ndarray, humps: int, xi: float, v_tol: float) -> bool:
    a, tau, free = _split(x, humps)
    freqs = _frequencies(free, humps)
    return bool(np.max(np.abs(_equations(x, humps, xi, v_tol))) < _TOL and np.all(a > 0)
                and np.all(np.diff(tau) > 0) and np.all(np.diff(freqs) > 0) and freqs[0] > 0)


def _solve_from(x0: np.ndarray, humps: int, xi: float, v_tol: float) -> np.ndarray | None:
    sol = root(_equations, x0, args=(humps, xi, v_tol), method="hybr",
               options={"xtol": 1e-15, "maxfev": 2000})
    return sol.x if _check(sol.x, humps, xi, v_tol) else None


def solve(humps: int, xi: float, v_tol: float,
          scaled: Callable[[float], tuple[list[float], list[float]]]
          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(amplitudes summing to 1, times in damped periods 2π/ω_d, the zero and hump
    frequencies / ω0) of the exact EI shaper; ``scaled(ξ)`` gives the K-scaled start as
    (amplitudes, times in damped periods). Raises ``ValueError`` if no solution is found."""
    def start(z: float) -> np.ndarray:
        a, tau = (np.asarray(v, float) for v in scaled(z))
        a = a / a.sum()
        return np.concatenate([a, tau[1:], _extrema(a, tau, z, humps)])

    x = _solve_from(start(xi), humps, xi, v_tol) if xi <= _DIRECT_XI else None
    if x is None:  # continuation in ζ from the undamped solution
        x = start(0.0)
        for z in np.linspace(0.0, xi, max(2, math.ceil(xi / 0.02)) + 1)[1:]:
            x = _solve_from(x, humps, float(z), v_tol)
            if x is None:
                raise ValueError(f"no {humps}-hump EI shaper found at xi = {xi:g} "
                                 f"(the solve failed at xi = {z:.3g}); for so much damping "
                                 "use zvd or zvdd")
    a, tau, free = _split(x, humps)
    return a, tau, _frequencies(free, humps)
