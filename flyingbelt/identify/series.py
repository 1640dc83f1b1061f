"""Modes (ω, ξ) from a logged free oscillation: spectrum first, then a damped-sinusoid fit.

1. Spectrum: a Hann-windowed FFT zero-padded ×16 (uneven samples interpolated onto the median
   step first); peaks are refined by a parabola through the log power. Peaks at sums,
   differences or doubles of stronger ones (the belt's nonlinearity makes them) are not modes.
2. Fit: y(t) = c0 + c1·t + Σ_k e^{−ξ_k ω_k t}(a_k cos ω_d,k t + b_k sin ω_d,k t) by nonlinear
   least squares (scipy.optimize.least_squares) on the actual sample times, with the linear
   coefficients projected out; uncertainties from the Jacobian at the optimum.
3. Cross-check: ξ from the logarithmic decrement of each mode's band-passed envelope.
4. Verdicts on the data: too short, gaps, clipping, drift, modes too close to separate.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal as sps
from scipy import stats
from scipy.optimize import least_squares

from flyingbelt.identify.logs import LogError, TimeSeries


@dataclass(frozen=True)
class ModeFit:
    """One identified mode: ω [rad/s], ξ, their standard errors and confidence intervals."""

    name: str
    omega: float
    xi: float
    omega_sd: float
    xi_sd: float
    omega_ci: tuple[float, float]
    xi_ci: tuple[float, float]
    amplitude_rad: float
    xi_logdec: float | None
    signal: str


@dataclass(frozen=True)
class SeriesResult:
    """What one signal told: the modes, the verdicts, and what to plot."""

    signal: str
    modes: list[ModeFit]
    verdicts: list[str]
    t: np.ndarray
    y: np.ndarray
    fitted: np.ndarray
    omega_grid: np.ndarray
    power: np.ndarray
    residual_rms_rad: float
    extra: dict = field(default_factory=dict)


def _sampling(t: np.ndarray) -> tuple[float, bool, list[str]]:
    dt = np.diff(t)
    med = float(np.median(dt))
    verdicts = []
    gaps = dt > 2.5 * med
    if np.any(gaps):
        missing = int(np.sum(np.round(dt[gaps] / med) - 1))
        verdicts.append(f"gaps: about {missing} samples missing in {int(np.sum(gaps))} gap(s); "
                        "fitted on the samples present")
    uniform = not np.any(gaps) and float(np.std(dt)) < 1e-3 * med
    return med, uniform, verdicts


def spectrum(t: np.ndarray, y: np.ndarray, omega_max: float, oversample: int = 16
             ) -> tuple[np.ndarray, np.ndarray]:
    """(ω grid [rad/s], power) of the detrended, Hann-tapered signal, zero-padded ×16.

    Uneven samples (jitter, gaps) are first interpolated linearly onto the median step: the
    spectrum only seeds the fit, which then uses the true sample times. (Lomb–Scargle would
    avoid the interpolation, at a hundred times the cost on a fine grid.)
    """
    med, uniform, _ = _sampling(t)
    if not uniform:
        tu = np.arange(t[0], t[-1], med)
        y, t = np.interp(tu, t, y), tu
    y = sps.detrend(y)
    T = t[-1] - t[0]
    taper = np.hanning(len(y))  # keeps a strong mode's side lobes below the weak modes
    nfft = oversample * (1 << (len(y) - 1).bit_length())
    P = np.abs(np.fft.rfft(y * taper, nfft)) ** 2
    w = 2 * np.pi * np.fft.rfftfreq(nfft, med)
    keep = (w >= 3 * 2 * np.pi / T) & (w <= omega_max)  # at least 3 cycles in the record
    return w[keep], P[keep]


def _peaks(w: np.ndarray, P: np.ndarray, resolution: float, max_modes: int, rel_power: float
           ) -> list[float]:
    idx, _ = sps.find_peaks(P)
    idx = idx[P[idx] >= rel_power * P[idx].max()] if idx.size else idx
    idx = idx[np.argsort(P[idx])[::-1]]
    chosen: list[int] = []
    for i in idx:
        if any(abs(w[i] - w[j]) < 2.5 * resolution for j in chosen):
            continue
        # a weak peak at a sum, difference or double of two stronger ones is a combination tone
        tones = [w[a] + w[b] for a in chosen for b in chosen] + \
                [abs(w[a] - w[b]) for a in chosen for b in chosen if a != b]
        if any(abs(w[i] - c) < 2 * resolution for c in tones):
            continue
        chosen.append(int(i))
        if len(chosen) == max_modes:
            break
    refined = []
    for i in chosen:
        if 0 < i < len(w) - 1 and np.all(P[i - 1:i + 2] > 0):
            a, b, c = np.log(P[i - 1:i + 2])
            d = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
            refined.append(float(w[i] + d * (w[i + 1] - w[i])))
        else:
            refined.append(float(w[i]))
    return sorted(refined)


def _basis(theta: np.ndarray, tau: np.ndarray) -> np.ndarray:
    cols = [np.ones_like(tau), tau]
    for w, z in theta.reshape(-1, 2):
        e = np.exp(-z * w * tau)
        wd = w * math.sqrt(max(1 - z * z, 1e-12))
        cols += [e * np.cos(wd * tau), e * np.sin(wd * tau)]
    return np.column_stack(cols)


def _full_model(p: np.ndarray, tau: np.ndarray, k: int) -> np.ndarray:
    return _basis(p[:2 * k], tau) @ p[2 * k:]


def fit_damped(t: np.ndarray, y: np.ndarray, omegas: list[float], xi0: float = 0.01):
    """Nonlinear least squares of the damped-sinusoid sum; returns (p, covariance, fitted)."""
    tau = t - t[0]
    k = len(omegas)
    theta0 = np.ravel([[w, xi0] for w in omegas])
    lo = np.ravel([[0.8 * w, 0.0] for w in omegas])
    hi = np.ravel([[1.2 * w, 0.5] for w in omegas])

    def projected(theta):
        B = _basis(theta, tau)
        coef, *_ = np.linalg.lstsq(B, y, rcond=None)
        return B @ coef - y

    vp = least_squares(projected, theta0, bounds=(lo, hi), x_scale="jac")
    B = _basis(vp.x, tau)
    coef, *_ = np.linalg.lstsq(B, y, rcond=None)
    p0 = np.concatenate([vp.x, coef])
    n_lin = len(coef)
    lo_full = np.concatenate([lo, np.full(n_lin, -np.inf)])
    hi_full = np.concatenate([hi, np.full(n_lin, np.inf)])
    full = least_squares(lambda p: _full_model(p, tau, k) - y, np.clip(p0, lo_full, hi_full),
                         bounds=(lo_full, hi_full), x_scale="jac")
    J = full.jac
    dof = max(1, len(y) - len(p0))
    s2 = float(full.fun @ full.fun) / dof
    cov = s2 * np.linalg.pinv(J.T @ J)
    return full.x, cov, _full_model(full.x, tau, k)


def log_decrement_xi(t: np.ndarray, y: np.ndarray, omega: float, dt: float) -> float | None:
    """ξ from the slope of the log envelope of y band-passed around ω (resampled evenly)."""
    tu = np.arange(t[0], t[-1], dt)
    yu = np.interp(tu, t, y)
    half = 0.12 * omega
    nyq = math.pi / dt
    if omega + half >= nyq:
        return None
    sos = sps.butter(2, [(omega - half) / nyq, (omega + half) / nyq], btype="band", output="sos")
    env = np.abs(sps.hilbert(sps.sosfiltfilt(sos, yu)))
    n = len(tu)
    sl = slice(n // 10, n - n // 10)
    if np.any(env[sl] <= 0):
        return None
    slope = np.polyfit(tu[sl], np.log(env[sl]), 1)[0]
    return float(-slope / omega)


def identify_signal(ts: TimeSeries, name: str, max_modes: int = 3, omega_max: float = 20.0,
                    confidence: float = 0.95, min_cycles: float = 10.0,
                    rel_power: float = 3e-3) -> SeriesResult:
    """Identify the modes in one signal of a time series (see the module docstring)."""
    if name not in ts.signals:
        raise LogError(f"{ts.source}: no signal {name!r}; it has {sorted(ts.signals)}")
    t, y = ts.t, ts.signals[name]
    if len(t) < 20:
        raise LogError(f"{ts.source}: {len(t)} samples are too few to identify anything")
    med, _, verdicts = _sampling(t)
    T = float(t[-1] - t[0])
    resolution = 2 * math.pi / T
    w, P = spectrum(t, y, min(omega_max, math.pi / med))
    omegas = _peaks(w, P, resolution, max_modes, rel_power)
    if not omegas:
        raise LogError(f"{ts.source}: signal {name!r} shows no oscillation")
    for a, b in itertools.pairwise(omegas):
        if b - a < 3 * resolution:
            verdicts.append(f"modes too close to separate: {a:.3f} and {b:.3f} rad/s are within "
                            f"3 x the resolution 2*pi/T = {resolution:.3f} rad/s; record longer")
    cycles = omegas[0] * T / (2 * math.pi)
    if cycles < min_cycles:
        verdicts.append(f"too short: {cycles:.1f} cycles of the slowest mode "
                        f"({omegas[0]:.3f} rad/s) in {T:.1f} s; at least {min_cycles:g} wanted")
    span = float(np.ptp(y))
    at_edge = np.mean((y >= y.max() - 1e-9 * span) | (y <= y.min() + 1e-9 * span))
    if at_edge > 0.01:
        verdicts.append(f"clipping: {100 * at_edge:.1f} % of samples sit at the extremes "
                        f"({np.degrees(y.min()):.3g}°, {np.degrees(y.max()):.3g}°)")
    p, cov, fitted = fit_damped(t, y, omegas)
    k = len(omegas)
    amp = np.hypot(p[2 * k + 2::2], p[2 * k + 3::2])
    fits = p[:2 * k:2]
    weak = [j for j in range(k) for i in range(k)
            if i != j and abs(fits[i] - fits[j]) < 2 * resolution and amp[j] < amp[i]]
    if weak:  # two components fitted to one mode: keep the stronger and fit again
        omegas = [float(fits[j]) for j in range(k) if j not in weak]
        p, cov, fitted = fit_damped(t, y, omegas)
        k = len(omegas)
    amp = np.hypot(p[2 * k + 2::2], p[2 * k + 3::2])
    drift = abs(p[2 * k + 1]) * T
    if drift > 0.1 * max(amp.max(), 1e-12):
        verdicts.append(f"drift: the baseline moved {np.degrees(drift):.3g}° over the record "
                        f"({100 * drift / amp.max():.0f} % of the largest amplitude)")
    q = stats.norm.ppf(0.5 + confidence / 2)
    modes = []
    for j in range(k):
        om, xi = float(p[2 * j]), float(p[2 * j + 1])
        sd_w, sd_x = (math.sqrt(max(cov[i, i], 0.0)) for i in (2 * j, 2 * j + 1))
        ld = log_decrement_xi(t, y, om, med) if om * T / (2 * math.pi) >= min_cycles else None
        modes.append(ModeFit(f"{name} mode {j + 1}", om, xi, sd_w, sd_x,
                             (om - q * sd_w, om + q * sd_w),
                             (max(0.0, xi - q * sd_x), xi + q * sd_x), float(amp[j]), ld, name))
        if ld is not None and xi > 0 and not 0.5 < ld / xi < 2:
            verdicts.append(f"{name} mode {j + 1}: the log decrement gives xi = {ld:.4f}, the fit "
                            f"{xi:.4f}; the damping is not well determined")
    rms = float(np.sqrt(np.mean((y - fitted) ** 2)))
    return SeriesResult(name, modes, verdicts, t, y, fitted, w, P, rms)
