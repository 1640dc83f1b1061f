"""The figures, one function each; degrees on the axes (the edge), radians in the data."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from flyingbelt.units import rad2deg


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
