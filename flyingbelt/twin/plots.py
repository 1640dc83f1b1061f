"""The twin's figures (matplotlib, PNG): where the buckle faced against the followed visitor,
and the belt's vibration, per strategy; degrees at this edge."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from flyingbelt.moves.settle import twist


def _wrapped(a: np.ndarray) -> np.ndarray:
    return np.degrees(np.arctan2(np.sin(a), np.cos(a)))


def facing(result, path: str | Path | None = None):
    """The followed visitor's bearing (ground truth), the vision's target and each strategy's
    buckle direction ε2, wrapped to ±180°."""
    fig, ax = plt.subplots(figsize=(10, 4))
    t = result.t
    ax.plot(t, _wrapped(result.bearing_rad), "k.", ms=1.5, label="followed visitor (truth)")
    ax.plot(t, _wrapped(result.targets_rad), color="0.6", lw=0.8, label="vision target")
    for run in result.first:
        name = run.name
        n = min(t.size, run.sim.t.size)
        ax.plot(t[:n], _wrapped(run.sim.epsilon2[:n]), lw=1, label=f"buckle, {name}")
    ax.set(xlabel="t [s]", ylabel="direction [deg]", ylim=(-185, 185),
           title=f"where the buckle of {result.belts[0].id} faces")
    ax.legend(fontsize=7, ncol=3, loc="lower left")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def vibration(result, path: str | Path | None = None):
    """α − ε2 and the twist about their rest values, per strategy."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
    for name, run in result.runs.items():
        res = run.sim
        axes[0].plot(res.t, np.degrees(res.torsion_error - res.torsion_error[0]), lw=0.8,
                     label=name)
        axes[1].plot(res.t, np.degrees(twist(res) - twist(res)[0]), lw=0.8, label=name)
    axes[0].set(ylabel="α − ε2 [deg]", title="the belt's vibration while tracking")
    axes[1].set(xlabel="t [s]", ylabel="twist [deg]")
    for ax in axes:
        ax.set_ylim(-30, 30)
    axes[0].legend(fontsize=7, ncol=4)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig


def save_all(result, out: Path) -> list[Path]:
    paths = [out / "twin_facing.png", out / "twin_vibration.png"]
    for f, p in zip((facing, vibration), paths, strict=True):
        plt.close(f(result, p))
    return paths
