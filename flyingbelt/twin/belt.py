"""The nonlinear belt model driven by the stage: the rotor angle α is the stage's position,
moving at constant speed within each 10 ms tick (piecewise linear through the positions at the
tick ends, α(0) = 0: the board just homed), integrated by ``model.simulate`` (the speed's jump
at every tick is an impulsive cable reaction there)."""

from __future__ import annotations

import time

import numpy as np

from flyingbelt.model.motion import PiecewiseMotion, sampled
from flyingbelt.model.simulate import SimResult, simulate
from flyingbelt.params import BeltParams
from flyingbelt.twin.targets import TICK_S

RTOL, ATOL = 1e-7, 1e-10


def stage_motion(alpha_rad: np.ndarray) -> PiecewiseMotion:
    """α through (k + 1)·10 ms ↦ ``alpha_rad[k]`` (the stage at tick k's end), from 0 at t = 0."""
    t = np.arange(alpha_rad.size + 1) * TICK_S
    return sampled(t, np.concatenate([[0.0], alpha_rad]), kind="linear")


def simulate_belt(params: BeltParams, alpha_rad: np.ndarray) -> tuple[SimResult, float]:
    """The belt's response sampled every tick, and the wall time it took [s]."""
    motion = stage_motion(alpha_rad)
    t0 = time.perf_counter()
    res = simulate(params, motion, alpha_rad.size * TICK_S, dt_out_s=TICK_S, rtol=RTOL,
                   atol=ATOL)
    return res, time.perf_counter() - t0
