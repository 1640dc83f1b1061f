"""Helpers for tuning a shaper against a linear belt model (notebook 04 and the CLI)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flyingbelt.planning import shaped_reference
from flyingbelt.shaping import Shaper


@dataclass(frozen=True)
class ShapedMove:
    """A step of ``move_rad`` through ``shaper``, and the linear belt's response to it."""

    t: np.ndarray
    alpha: np.ndarray  # the shaped reference [rad]
    response: dict[str, np.ndarray]  # the linear model's outputs [rad]
    shaper_end_s: float

    def residual_pkpk(self, output: str = "torsion_error") -> float:
        """Peak-to-peak of ``output`` after the shaper has finished [rad]."""
        y = self.response[output][self.t >= self.shaper_end_s]
        return float(np.ptp(y))


def shaped_move(lin, shaper: Shaper | None, move_rad: float, t_end_s: float | None = None,
                ts_s: float = 0.01) -> ShapedMove:
    """A step at t = 0 through ``shaper`` (None: the raw step) on the linear model ``lin``."""
    dt = shaper.ts_s if shaper is not None else ts_s
    end = 0.0 if shaper is None else shaper.duration_s
    t_end = t_end_s if t_end_s is not None else end + 20.0
    if shaper is None:
        t = np.arange(0.0, t_end + dt / 2, dt)
        alpha = np.where(t > 0, move_rad, 0.0)  # the target jumps just after t = 0
    else:
        t, alpha = shaped_reference(shaper, move_rad, t_end)
    return ShapedMove(t, alpha, lin.step(t, alpha), end + dt)
