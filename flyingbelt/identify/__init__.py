"""Identify a belt's modes from logged oscillations: the installer's calibration step.

``identify_log(path)`` reads either log format (see ``flyingbelt.identify.logs``) and returns
an ``Identification``: modes with confidence intervals, and verdicts on what is unreliable.
Its ``modal_set()`` carries the intervals as bands, for a band-robust shaper.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from flyingbelt.identify.logs import (
    LogError,
    kind_of,
    read_period_log,
    read_time_series,
)
from flyingbelt.identify.periods import IdentificationWarning, estimate_periods
from flyingbelt.identify.series import identify_signal
from flyingbelt.modes import ModalSet, Mode

__all__ = [
    "Identification",
    "IdentificationWarning",
    "IdentifiedMode",
    "LogError",
    "identify_log",
]


@dataclass(frozen=True)
class IdentifiedMode:
    """ω [rad/s] with its confidence interval; ξ (None from a period log) with its interval."""

    name: str
    omega: float
    omega_ci: tuple[float, float]
    xi: float | None = None
    xi_ci: tuple[float, float] | None = None
    source: str = ""
    amplitude_rad: float | None = None


@dataclass(frozen=True)
class Identification:
    modes: list[IdentifiedMode]
    verdicts: list[str]
    kind: str
    details: list = field(default_factory=list)

    def modal_set(self, default_xi: float = 0.0) -> ModalSet:
        """The modes as a ``ModalSet`` whose bands are the confidence intervals."""
        out = []
        for m in self.modes:
            lo, hi = m.omega_ci
            hi = hi if math.isfinite(hi) else 2 * m.omega
            out.append(Mode(m.omega, default_xi if m.xi is None else min(m.xi, 0.999), m.name,
                            (min(lo, m.omega), max(hi, m.omega))))
        return ModalSet(tuple(out))

    def to_json(self) -> dict:
        return {"modes": [{"name": m.name, "omega_rad_s": m.omega, "xi": m.xi,
                           "omega_ci_rad_s": list(m.omega_ci),
                           "xi_ci": None if m.xi_ci is None else list(m.xi_ci)}
                          for m in self.modes],
                "verdicts": self.verdicts}


def _merge(fits, resolution: float) -> list[IdentifiedMode]:
    """Modes seen in several signals within one resolution width are one mode: the inverse-
    variance mean, and the union of the intervals (the signals may see different members of a
    pair the record cannot resolve, like the belt's two swings)."""
    fits = sorted(fits, key=lambda f: f.omega)
    groups: list[list] = []
    for f in fits:
        if groups and f.omega - groups[-1][-1].omega < resolution:
            groups[-1].append(f)
        else:
            groups.append([f])
    out = []
    for k, g in enumerate(groups, start=1):
        w = [1 / max(f.omega_sd, 1e-12) ** 2 for f in g]
        omega = sum(wi * f.omega for wi, f in zip(w, g, strict=True)) / sum(w)
        wx = [1 / max(f.xi_sd, 1e-12) ** 2 for f in g]
        xi = sum(wi * f.xi for wi, f in zip(wx, g, strict=True)) / sum(wx)
        ci = (min(f.omega_ci[0] for f in g), max(f.omega_ci[1] for f in g))
        xci = (min(f.xi_ci[0] for f in g), max(f.xi_ci[1] for f in g))
        out.append(IdentifiedMode(f"mode {k}", omega, ci, xi, xci,
                                  "+".join(sorted({f.signal for f in g})),
                                  max(f.amplitude_rad for f in g)))
    return _drop_tones(out, resolution)


def _drop_tones(modes: list[IdentifiedMode], resolution: float) -> list[IdentifiedMode]:
    """A weaker mode at a double, sum or difference of stronger ones (across all signals) is a
    combination tone of the belt's nonlinearity, not a mode of its own."""
    keep = []
    for m in modes:
        stronger = [a for a in modes if a is not m and a.amplitude_rad > m.amplitude_rad]
        tones = [a.omega + b.omega for a in stronger for b in stronger] + \
                [abs(a.omega - b.omega) for a in stronger for b in stronger if a is not b]
        if not any(abs(m.omega - c) < 2 * resolution for c in tones):
            keep.append(m)
    return [IdentifiedMode(f"mode {k}", *(getattr(m, f) for f in
                                          ("omega", "omega_ci", "xi", "xi_ci", "source",
                                           "amplitude_rad")))
            for k, m in enumerate(keep, start=1)]


def identify_log(path: str | Path, signals: list[str] | None = None, max_modes: int = 3,
                 reaction_sd_s: float = 0.1, confidence: float = 0.95) -> Identification:
    """Identify the modes in a period log or a time-series log."""
    kind = kind_of(path)
    if kind == "period":
        trials = read_period_log(path)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", IdentificationWarning)
            est = estimate_periods(trials, reaction_sd_s, confidence)
        verdicts = [str(w.message) for w in caught]
        for w in caught:
            warnings.warn(w.message, stacklevel=2)
        modes = [IdentifiedMode(e.name, e.omega, e.omega_ci, None, None, "stopwatch")
                 for e in sorted(est, key=lambda e: e.omega)]
        return Identification(modes, verdicts, kind, est)
    ts = read_time_series(path)
    names = signals or list(ts.signals)
    results = [identify_signal(ts, n, max_modes=max_modes, confidence=confidence)
               for n in names]
    verdicts = list(dict.fromkeys(v for r in results for v in r.verdicts))
    for v in verdicts:
        warnings.warn(IdentificationWarning(f"{path}: {v}"), stacklevel=2)
    modes = _merge([m for r in results for m in r.modes], 2 * math.pi / ts.duration_s)
    return Identification(modes, verdicts, kind, results)
