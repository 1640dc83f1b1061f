"""Prescribed rotor motion α(t) [rad] with its rate and acceleration, for the simulation.

A motion is anything with ``eval3(t) -> [α, α̇, α̈]`` and ``jumps``: the times where α̇ is
discontinuous (the simulation applies the impulsive cable reaction there). Piecewise polynomials
cover every profile we plan (constant velocity, S-curves, sampled references); any callable with
its derivatives works too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numba
import numpy as np
from scipy.interpolate import CubicSpline, PPoly


@numba.njit(cache=True)
def _ppoly_eval3(c, x, t, piece_lo, piece_hi):
    """α, α̇, α̈ of a PPoly (c: (deg+1, k), x: (k+1,)) at t, with the piece index clamped to
    [piece_lo, piece_hi] so that a segment's last stage sees its own piece (not the next)."""
    i = np.searchsorted(x, t, side="right") - 1
    i = min(max(i, piece_lo), piece_hi)
    s = t - x[i]
    deg = c.shape[0] - 1
    a0 = 0.0
    a1 = 0.0
    a2 = 0.0
    for k in range(deg + 1):  # Horner on the value and its two derivatives
        a2 = a2 * s + 2.0 * a1
        a1 = a1 * s + a0
        a0 = a0 * s + c[k, i]
    out = np.empty(3)
    out[0] = a0
    out[1] = a1
    out[2] = a2
    return out


@dataclass(frozen=True)
class PiecewiseMotion:
    """α(t) as a piecewise polynomial (scipy PPoly layout); constant beyond its ends."""

    breaks: np.ndarray
    coeffs: np.ndarray
    jumps: tuple[float, ...] = field(default=())
    _range: tuple[int, int] = field(default=(0, -1), compare=False)

    @classmethod
    def from_ppoly(cls, pp: PPoly) -> PiecewiseMotion:
        """Wrap a PPoly, extended by constant pieces before and after; α̇ jumps are found."""
        x, c = np.asarray(pp.x, float), np.asarray(pp.c, float)
        deg = c.shape[0]
        end_value = pp(x[-1])
        start = np.zeros((deg, 1))
        start[-1, 0] = pp(x[0])
        stop = np.zeros((deg, 1))
        stop[-1, 0] = end_value
        span = max(1.0, x[-1] - x[0])
        x = np.concatenate([[x[0] - 1e6 * span], x, [x[-1] + 1e6 * span]])
        c = np.concatenate([start, c, stop], axis=1)
        full = PPoly(c, x)
        d = full.derivative()
        inner = x[1:-1]
        jumps = tuple(float(t) for t in inner
                      if abs(d(t) - d(np.nextafter(t, -np.inf))) > 1e-9)
        return cls(x, np.ascontiguousarray(c), jumps)

    def segment(self, t0: float, t1: float) -> PiecewiseMotion:
        """The same motion, its pieces clamped to those that cover [t0, t1)."""
        lo = int(np.searchsorted(self.breaks, t0, side="right") - 1)
        hi = int(np.searchsorted(self.breaks, np.nextafter(t1, -np.inf), side="right") - 1)
        return PiecewiseMotion(self.breaks, self.coeffs, self.jumps, (lo, hi))

    def eval3(self, t: float) -> np.ndarray:
        hi = self._range[1] if self._range[1] >= 0 else self.coeffs.shape[1] - 1
        return _ppoly_eval3(self.coeffs, self.breaks, float(t), self._range[0], hi)

    def __call__(self, t) -> np.ndarray:
        """α, α̇, α̈ at the times t: an array of shape (3, len(t))."""
        return np.array([self.eval3(ti) for ti in np.atleast_1d(t)]).T

    @property
    def t_span(self) -> tuple[float, float]:
        return float(self.breaks[1]), float(self.breaks[-2])


@dataclass(frozen=True)
class CallableMotion:
    """α(t) from user functions for α, α̇, α̈ (radians, seconds); ``jumps`` where α̇ jumps."""

    alpha: Callable[[float], float]
    alpha_d: Callable[[float], float]
    alpha_dd: Callable[[float], float]
    jumps: tuple[float, ...] = ()

    def eval3(self, t: float) -> np.ndarray:
        return np.array([self.alpha(t), self.alpha_d(t), self.alpha_dd(t)], dtype=float)

    def segment(self, t0: float, t1: float) -> CallableMotion:
        return self

    def __call__(self, t) -> np.ndarray:
        return np.array([self.eval3(ti) for ti in np.atleast_1d(t)]).T


def hold(angle_rad: float = 0.0) -> PiecewiseMotion:
    """The rotor standing still at ``angle_rad``."""
    return PiecewiseMotion.from_ppoly(PPoly(np.array([[0.0], [angle_rad]]), np.array([0.0, 1.0])))


def ramp(start_rad: float, stop_rad: float, rate_rad_s: float, t0_s: float = 0.0
         ) -> PiecewiseMotion:
    """A constant-velocity move from ``start`` to ``stop`` at ``rate`` [rad/s], from ``t0``."""
    if not rate_rad_s > 0:
        raise ValueError(f"rate must be > 0 rad/s, got {rate_rad_s}")
    duration = abs(stop_rad - start_rad) / rate_rad_s
    if duration == 0:
        return hold(start_rad)
    slope = np.sign(stop_rad - start_rad) * rate_rad_s
    return PiecewiseMotion.from_ppoly(
        PPoly(np.array([[slope], [start_rad]]), np.array([t0_s, t0_s + duration])))


def sampled(t_s, alpha_rad, kind: str = "linear") -> PiecewiseMotion:
    """A sampled α: ``linear`` (piecewise linear, α̇ jumps at samples) or ``cubic`` (C² spline
    with zero end slopes)."""
    t_s, alpha_rad = np.asarray(t_s, float), np.asarray(alpha_rad, float)
    if t_s.ndim != 1 or t_s.shape != alpha_rad.shape or len(t_s) < 2:
        raise ValueError("sampled motion needs t and alpha of the same length >= 2")
    if not (np.all(np.isfinite(t_s)) and np.all(np.isfinite(alpha_rad))):
        raise ValueError("sampled motion: t and alpha must be finite (no NaN or inf)")
    if np.any(np.diff(t_s) <= 0):
        raise ValueError("sampled motion: t must be strictly increasing")
    if kind == "linear":
        slopes = np.diff(alpha_rad) / np.diff(t_s)
        return PiecewiseMotion.from_ppoly(PPoly(np.vstack([slopes, alpha_rad[:-1]]), t_s))
    if kind == "cubic":
        return PiecewiseMotion.from_ppoly(CubicSpline(t_s, alpha_rad, bc_type="clamped"))
    raise ValueError(f"kind must be 'linear' or 'cubic', got {kind!r}")
