"""Model updating: which value of one physical parameter gives a wanted modal frequency.

Used to explain a measured (or published) frequency that the nominal model misses, and by the
identification step to fit the model to a real belt.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from flyingbelt.model.linear import linearize
from flyingbelt.params import BeltParams

#: Parameters that can be updated, each with its accessor into ``BeltParams`` fields.
UPDATABLE = {
    "Jz": lambda p, v: p.replace(J2_kgm2=(p.J2_kgm2[0], p.J2_kgm2[1], v)),
    "J_scale": lambda p, v: p.replace(J2_kgm2=tuple(v * j for j in p.J2_kgm2)),
    "c2_m": lambda p, v: p.replace(c2_m=v),
    "r1_m": lambda p, v: p.replace(r1_m=v),
    "r2_m": lambda p, v: p.replace(r2_m=v),
    "cable_length_m": lambda p, v: p.replace(cable_lengths_m=(v, v, v)),
}


@dataclass(frozen=True)
class Update:
    """The parameter ``name`` set to ``value`` gives ``omega`` [rad/s] on mode ``mode``."""

    name: str
    value: float
    nominal: float
    mode: str
    omega: float
    params: BeltParams

    @property
    def change(self) -> float:
        """Relative change from the nominal value."""
        return self.value / self.nominal - 1.0


def _nominal(params: BeltParams, name: str) -> float:
    return {"Jz": params.J2_kgm2[2], "J_scale": 1.0, "c2_m": params.c2_m, "r1_m": params.r1_m,
            "r2_m": params.r2_m, "cable_length_m": params.cable_lengths_m[0]}[name]


def mode_omega(params: BeltParams, mode: str) -> float:
    """ω [rad/s] of the first mode whose name starts with ``mode`` ("torsion", "swing")."""
    for m in linearize(params).modes:
        if m.name.startswith(mode):
            return m.omega
    raise ValueError(f"no mode named {mode!r}")


def fit_parameter(params: BeltParams, name: str, omega_target: float, mode: str = "torsion",
                  bracket: tuple[float, float] = (0.5, 2.0)) -> Update:
    """Solve ω_mode(params with ``name`` = v) = ``omega_target`` for v, within ``bracket``
    (relative to the nominal value). Raises ``ValueError`` if no value in the bracket works."""
    if name not in UPDATABLE:
        raise ValueError(f"parameter {name!r} cannot be updated; choose from {sorted(UPDATABLE)}")
    if not omega_target > 0:
        raise ValueError(f"omega_target must be > 0 rad/s, got {omega_target}")
    nominal = _nominal(params, name)

    def gap(v: float) -> float:
        try:
            return mode_omega(UPDATABLE[name](params, v), mode) - omega_target
        except ValueError:  # an invalid belt (e.g. triangle inequality) inside the bracket
            return float("nan")

    lo, hi = bracket[0] * nominal, bracket[1] * nominal
    g_lo, g_hi = gap(lo), gap(hi)
    if not (g_lo * g_hi < 0):
        ends = ", ".join("an invalid belt" if g != g else f"{g + omega_target:.4g} rad/s"
                         for g in (g_lo, g_hi))
        raise ValueError(f"no {name} in [{lo:.4g}, {hi:.4g}] gives {mode} ω = {omega_target} "
                         f"rad/s (the ends give {ends})")
    value = brentq(gap, lo, hi, xtol=1e-12 * abs(nominal), rtol=1e-12)
    updated = UPDATABLE[name](params, value)
    return Update(name, value, nominal, mode, mode_omega(updated, mode), updated)


@dataclass(frozen=True)
class JointUpdate:
    """Several parameters fitted together; ``plausible`` if each stays within ``limits`` of its
    nominal value (relative)."""

    values: dict[str, float]
    nominal: dict[str, float]
    omegas: dict[str, float]
    params: BeltParams
    plausible: bool


def fit_parameters(params: BeltParams, names: tuple[str, ...], targets: dict[str, float],
                   limits: float = 0.3) -> JointUpdate:
    """Fit len(targets) parameters so that the modes named in ``targets`` (e.g.
    {"torsion": 3.6, "swing": 2.55}) get those ω [rad/s]."""
    from scipy.optimize import least_squares

    if len(names) != len(targets):
        raise ValueError(f"fit as many parameters as targets: {names} for {list(targets)}")
    for n in names:
        if n not in UPDATABLE:
            raise ValueError(f"parameter {n!r} cannot be updated; choose from {sorted(UPDATABLE)}")
    nominal = {n: _nominal(params, n) for n in names}

    def build(x):
        p = params
        for n, v in zip(names, x, strict=True):
            p = UPDATABLE[n](p, v * nominal[n])
        return p

    def gap(x):
        try:
            p = build(x)
            return [mode_omega(p, m) / w - 1 for m, w in targets.items()]
        except ValueError:
            return [1.0] * len(targets)

    sol = least_squares(gap, np.ones(len(names)), bounds=(0.2, 5.0), xtol=1e-14, ftol=1e-14)
    fitted = build(sol.x)
    values = {n: float(x * nominal[n]) for n, x in zip(names, sol.x, strict=True)}
    omegas = {m: mode_omega(fitted, m) for m in targets}
    ok = all(abs(x - 1) <= limits for x in sol.x)
    return JointUpdate(values, nominal, omegas, fitted, ok)
