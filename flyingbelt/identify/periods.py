"""Modes from an installer's stopwatch: ω per mode with a confidence interval.

Error model: starting and stopping a stopwatch each add an independent reaction-time error
of standard deviation σ_r (default 0.1 s), so a trial of c cycles timed at S seconds gives the
period T = S / c with σ_T = √2 σ_r / c. Trials combine by inverse-variance weights (∝ c²);
outliers (more than 4 robust standard deviations from the median, MAD-based, measured in
units of each trial's own σ_T) are dropped. The interval uses the larger of the model's
variance and the trials' own scatter, with Student's t for few trials.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats

from flyingbelt.identify.logs import PeriodTrial


class IdentificationWarning(UserWarning):
    """Something about the data makes a result less reliable; the message says what."""


@dataclass(frozen=True)
class PeriodEstimate:
    name: str
    omega: float  # [rad/s]
    omega_ci: tuple[float, float]  # [rad/s]
    period_s: float
    period_sd_s: float
    trials_used: int
    outliers: tuple[int, ...]  # indices into that mode's trials


def estimate_periods(trials: list[PeriodTrial], reaction_sd_s: float = 0.1,
                     confidence: float = 0.95) -> list[PeriodEstimate]:
    if not reaction_sd_s > 0:
        raise ValueError(f"reaction_sd_s must be > 0 s, got {reaction_sd_s}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    out = []
    for name in dict.fromkeys(t.mode for t in trials):
        mine = [t for t in trials if t.mode == name]
        c = np.array([t.cycles for t in mine])
        T = np.array([t.seconds for t in mine]) / c
        sd = math.sqrt(2) * reaction_sd_s / c
        keep = np.ones(len(T), bool)
        if len(T) >= 3:
            z = (T - np.median(T)) / sd
            mad = 1.4826 * np.median(np.abs(z - np.median(z)))
            keep = np.abs(z - np.median(z)) <= 4 * max(mad, 1.0)
        outliers = tuple(int(i) for i in np.flatnonzero(~keep))
        if outliers:
            warnings.warn(IdentificationWarning(
                f"{name}: dropped {len(outliers)} outlying trial(s): "
                + ", ".join(f"{mine[i].cycles:g} cycles in {mine[i].seconds:g} s"
                            for i in outliers)), stacklevel=2)
        T, sd = T[keep], sd[keep]
        w = 1 / sd**2
        mean = float(np.sum(w * T) / np.sum(w))
        var_model = 1 / float(np.sum(w))
        if len(T) >= 2:
            # scatter of the trials about the mean, in the same weighting
            chi2 = float(np.sum(w * (T - mean) ** 2)) / (len(T) - 1)
            var = var_model * max(1.0, chi2)
            q = stats.t.ppf(0.5 + confidence / 2, df=len(T) - 1) if chi2 > 1 else \
                stats.norm.ppf(0.5 + confidence / 2)
        else:
            warnings.warn(IdentificationWarning(
                f"{name}: a single trial; its interval rests on the reaction-time model alone "
                "(time the mode at least three times)"), stacklevel=2)
            var = var_model
            q = stats.norm.ppf(0.5 + confidence / 2)
        sdT = math.sqrt(var)
        lo_T, hi_T = mean - q * sdT, mean + q * sdT
        omega = 2 * math.pi / mean
        ci = (2 * math.pi / hi_T, 2 * math.pi / lo_T if lo_T > 0 else math.inf)
        out.append(PeriodEstimate(name, omega, ci, mean, sdT, len(T), outliers))
    return out
