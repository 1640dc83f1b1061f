"""Moves on the nonlinear model through the stepper model, as ``scenarios`` runs them.

A strategy is ``"constant_velocity"`` (the paper's 60°/s rate limiter) or a ``MoveStrategy``
(the router; K = 1 for h2 and h2_turns). Targets are sampled at the firmware's 100 Hz tick,
shaped, followed by the stepper model (the firmware's follower at the scenario's limits, the
limiter's output as where each tick's motion ends) and simulated.
"""

from __future__ import annotations

import math

import numpy as np

from flyingbelt.model.motion import sampled
from flyingbelt.model.simulate import SimResult, simulate
from flyingbelt.moves.settle import MoveSettle, move_settle
from flyingbelt.moves.strategy import MoveStrategy
from flyingbelt.params import BeltParams
from flyingbelt.planning import constant_velocity, stepper
from flyingbelt.scenarios import Scenario

TS_S = 0.01
DEFAULT_SCENARIO = Scenario()  # the firmware's defaults: follower, 180°/s, 720°/s²


def step_targets(t: np.ndarray, moves: list[tuple[float, float]]) -> np.ndarray:
    """Targets at the ticks ``t``: each (time [s], absolute target [rad]) holds from just
    after its time (the rotor rests at 0 before the first)."""
    out = np.zeros(t.size)
    for when, target in sorted(moves):
        out[t > when] = target
    return out


def reference(strategy, t: np.ndarray, targets: np.ndarray, sc: Scenario) -> np.ndarray:
    """The commanded reference at the ticks: shaped by the router, or rate-limited."""
    if strategy == "constant_velocity":
        changes = np.flatnonzero(np.diff(targets)) + 1
        if changes.size > 1:
            raise ValueError("constant_velocity takes one move only")
        if changes.size == 0:
            return targets.copy()
        t0 = t[changes[0] - 1]
        return constant_velocity(targets[-1], sc.cv_rate, t0)(t)[0]
    if not isinstance(strategy, MoveStrategy):
        raise TypeError(f"strategy must be 'constant_velocity' or a MoveStrategy, got "
                        f"{type(strategy).__name__}")
    return strategy.filter(targets, initial=0.0)


def run_targets(params: BeltParams, strategy, moves: list[tuple[float, float]],
                t_end_s: float, sc: Scenario = DEFAULT_SCENARIO) -> SimResult:
    """Simulate the belt following the timed targets ``moves`` under ``strategy``."""
    t = np.arange(0.0, t_end_s + TS_S / 2, TS_S)
    targets = step_targets(t, moves)
    ref = reference(strategy, t, targets, sc)
    if sc.actuator == "ideal":
        motion = sampled(t, ref, kind="linear")
    else:
        motion, _ = stepper(t, ref, *sc.stepper_limits, mode=sc.stepper_mode, rest_rad=targets)
    return simulate(params, motion, t_end_s, rtol=1e-7, atol=1e-10)


def settle_move(params: BeltParams, strategy, move_rad: float, t_end_s: float = 20.0,
                sc: Scenario = DEFAULT_SCENARIO) -> MoveSettle:
    """A rest-to-rest move of ``move_rad`` at t = 0: its settle time and residuals."""
    if not (math.isfinite(move_rad) and move_rad != 0):
        raise ValueError(f"move_rad must be finite and non-zero, got {move_rad!r}")
    res = run_targets(params, strategy, [(0.0, move_rad)], t_end_s, sc)
    return move_settle(res, move_rad, sc.settle_rad)
