"""The figures, one function each; degrees on the axes (the edge), radians in the data."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from flyingbelt.units import DEG, rad2deg


def frf(lin, omega_rad_s: np.ndarray | None = None, paper_omegas=(2.58, 3.55), ax=None):
    """The paper's FRF figure: |α → ε2|, |α → ϑ2| and |α → α − ε2| against ω [rad/s]."""
    omega = np.logspace(-0.5, 1.3, 2000) if omega_rad_s is None else omega_rad_s
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    for name, label in (("epsilon2", "ε2 / α"), ("torsion_error", "(α − ε2) / α"),
                        ("theta2", "ϑ2 / α")):
        mag = np.abs(lin.frf(omega, name))
        if np.max(mag) > 1e-9:
            ax.loglog(omega, mag, label=label)
    for m in lin.modes:
        ax.axvline(m.omega, color="0.7", lw=0.8, ls="--")
    for w in paper_omegas:
        ax.axvline(w, color="tab:red", lw=0.8, ls=":")
    ax.set_xlabel("ω [rad/s]")
    ax.set_ylabel("|gain| [rad/rad]")
    ax.set_title("FRF of the linearized belt (dashed: our modes, dotted red: the paper's)")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    return ax


def simulation(res, ax=None, label: str | None = None):
    """Three panels: α, the residual torsion α − ε2 and the nutation ϑ2 − ϑ2,eq [deg]."""
    if ax is None:
        _, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    ax[0].plot(res.t, rad2deg(res.alpha[0]), label=label)
    ax[1].plot(res.t, rad2deg(res.torsion_error), label=label)
    ax[2].plot(res.t, rad2deg(res.nutation_error), label=label)
    for a, y in zip(ax, ("α [deg]", "α − ε2 [deg]", "ϑ2 − ϑ2,eq [deg]"), strict=True):
        a.set_ylabel(y)
        a.grid(True, alpha=0.3)
    ax[-1].set_xlabel("t [s]")
    return ax


def ptp(results: dict, ax=None):
    """The paper's three-panel PTP figure: α, the residual torsion α − ε2, the nutation."""
    if ax is None:
        _, ax = plt.subplots(3, 1, sharex=True, figsize=(9, 8))
    for name, (res, _, _) in results.items():
        simulation(res, ax, label=name)
    ax[0].legend()
    ax[0].set_title("180° point-to-point move on the nonlinear model")
    return ax


def sensitivity(shapers: dict, omegas, xi: float = 0.0, ax=None, omega_rad_s=None,
                model_omegas=()):
    """V(ω) of each shaper at damping ``xi``, with the design modes ``omegas`` (dashed) and,
    if given, the model's modes ``model_omegas`` (dotted red) marked; legend and labels."""
    w = np.linspace(0.5, 8.0, 1500) if omega_rad_s is None else omega_rad_s
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    for name, s in shapers.items():
        ax.plot(w, s.sensitivity(w, xi), label=f"{name} ({s.duration_s:.2f} s)")
    for i, om in enumerate(omegas):
        ax.axvline(om, color="0.5", ls="--", lw=0.9, label="design modes" if i == 0 else None)
    for i, om in enumerate(model_omegas):
        ax.axvline(om, color="tab:red", ls=":", lw=1.2,
                   label="model's modes" if i == 0 else None)
    ax.axhline(0.05, color="0.8", lw=0.8, label="5 %")
    ax.set(xlabel="ω [rad/s]", ylabel="residual vibration V [-]", ylim=(0, 1.05),
           title="shaper sensitivity V(ω)")
    ax.legend(fontsize=8)
    return ax


def turn_residuals(shapers: dict, omega_rad_s: float, rho_m: float, moves_deg=None, ax=None):
    """The swing a move leaves (closed form ρ·R(D), ``flyingbelt.shaping.turns``) against the
    move's length, one line per shaper; mm on the y axis."""
    from flyingbelt.shaping.turns import turn_residual

    moves = np.linspace(1.0, 180.0, 60) if moves_deg is None else np.asarray(moves_deg)
    if ax is None:
        _, ax = plt.subplots(figsize=(7, 4))
    for name, s in shapers.items():
        swing = [1e3 * rho_m * turn_residual(s.taps, s.ts_s, d * DEG, omega_rad_s)
                 for d in moves]
        ax.plot(moves, swing, label=f"{name} ({s.duration_s:.2f} s)")
    ax.set(xlabel="move [deg]", ylabel="swing left [mm]", yscale="log",
           title="the turn's swing (closed form)")
    ax.legend()
    return ax
