"""Independent oracles for the shaper tests, written from the definitions, not from the
package's condition rows (``flyingbelt.shaping.conditions``): not a test module."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog


def residual_vibration(taps, ts_s: float, omega: float, xi: float = 0.0) -> float:
    """V(ω, ξ) of impulses h_i at t_i = i·Ts: the residual vibration after the shaped impulse
    train relative to one unit impulse,

        V = e^{−ξω t_n} √(C² + S²),
        C = Σ h_i e^{ξω t_i} cos(ω_d t_i),  S = Σ h_i e^{ξω t_i} sin(ω_d t_i),

    with ω_d = ω√(1 − ξ²); e^{−ξω t_n} is folded into the sums (no overflow)."""
    h = np.asarray(taps, dtype=float)
    t = np.arange(h.size) * ts_s
    w_d = omega * math.sqrt(1.0 - xi * xi)
    decay = np.exp(xi * omega * (t - t[-1]))
    c = float(np.sum(h * decay * np.cos(w_d * t)))
    s = float(np.sum(h * decay * np.sin(w_d * t)))
    return math.hypot(c, s)


def taylor_bound(taps, ts_s: float, d_sigma: complex, order: int) -> float:
    """How large V may be at σ + Δσ if V and its derivatives up to ``order`` vanish at σ:
    |Δσ t_n|^{r+1} / (r+1)! · e^{|Re Δσ| t_n} (the Taylor remainder of Σ h e^{σ(t − t_n)},
    Σ h = 1, h ≥ 0)."""
    t_n = (len(taps) - 1) * ts_s
    r = order + 1
    return (abs(d_sigma) * t_n) ** r / math.factorial(r) * math.exp(abs(d_sigma.real) * t_n)


def sigma(omega: float, xi: float) -> complex:
    return complex(xi * omega, omega * math.sqrt(1.0 - xi * xi))


def zero_vibration_rows(modes, n: int, ts_s: float) -> np.ndarray:
    """Real rows of Σ h_i t_i^k e^{σ t_i} = 0 for k = 0..order of each (ω, ξ, order): V = 0 and
    its derivatives in ω and ξ up to the order, all being F^{(k)}(σ) times factors ≠ 0."""
    t = np.arange(n) * ts_s
    rows = []
    for omega, xi, order in modes:
        e = np.exp(sigma(omega, xi) * (t - t[-1]))
        tau = t / max(t[-1], ts_s)
        for k in range(order + 1):
            c = tau**k * e
            rows += [c.real, c.imag]
    rows = np.array(rows)
    return rows / np.maximum(np.linalg.norm(rows, axis=1, keepdims=True), 1e-300)


def feasible(modes, n: int, ts_s: float) -> bool:
    """Is there h ≥ 0, Σh = 1, of n taps meeting every mode's conditions? (scipy's linprog)."""
    rows = zero_vibration_rows(modes, n, ts_s)
    a_eq = np.vstack([rows, np.ones(n)])
    b_eq = np.zeros(a_eq.shape[0])
    b_eq[-1] = 1.0
    res = linprog(np.zeros(n), A_eq=a_eq, b_eq=b_eq, bounds=(0, None), method="highs")
    return res.status == 0


def brute_force_n_min(modes, ts_s: float, start: int = 2, stop: int = 2000) -> int:
    """The shortest feasible length, scanning n upward one at a time."""
    for n in range(start, stop):
        if feasible(modes, n, ts_s):
            return n
    raise AssertionError(f"no feasible length below {stop}")
