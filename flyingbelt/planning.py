"""Motion profiles for the rotor, and the stepper layer that turns a reference into motion.

* ``shortest_path``: the firmware's limiter (§III) — a target wraps every 360° and is reached the
  shortest way from the previous one, clamped to the stage's range.
* ``constant_velocity``: a rate limiter (the paper's "linear position rate change limiter").
* ``s_curve``: the jerk-limited 3rd-degree piecewise polynomial, computed by ruckig.
* ``shaped_reference``: a step (or any sampled reference) through a ``Shaper``.
* ``stepper``: an AccelStepper-style tracker (maximum speed, acceleration, integer steps of the
  stage) — what the motor does with a reference — with a report of where it could not follow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from ruckig import InputParameter, Result, Ruckig, Trajectory
from scipy.interpolate import CubicSpline

from flyingbelt.model.motion import PiecewiseMotion, ramp, sampled
from flyingbelt.shaping import Shaper

STEPS_PER_REV = 10_000  # the paper's stage: 10 000 steps per revolution (0.036°)


def shortest_path(target_rad: float, previous_rad: float,
                  range_rad: tuple[float, float] = (-math.inf, math.inf)) -> float:
    """The absolute angle ≡ ``target_rad`` (mod 2π) nearest to ``previous_rad``, moved by whole
    turns into ``range_rad`` when the nearest one is outside it (then clamped)."""
    if not (math.isfinite(target_rad) and math.isfinite(previous_rad)):
        raise ValueError(f"angles must be finite, got target {target_rad}, previous {previous_rad}")
    lo, hi = range_rad
    s = target_rad + 2 * math.pi * math.floor((previous_rad - target_rad) / (2 * math.pi) + 0.5)
    if s > hi:
        s -= 2 * math.pi * math.ceil((s - hi) / (2 * math.pi))
    if s < lo:
        s += 2 * math.pi * math.ceil((lo - s) / (2 * math.pi))
    return min(max(s, lo), hi)


def constant_velocity(move_rad: float, rate_rad_s: float, t0_s: float = 0.0) -> PiecewiseMotion:
    """From 0 to ``move_rad`` at a constant ``rate_rad_s`` (velocity jumps at both ends)."""
    return ramp(0.0, move_rad, rate_rad_s, t0_s)


def s_curve(move_rad: float, v_max: float, a_max: float, j_max: float, t0_s: float = 0.0,
            dt_s: float = 1e-3) -> tuple[PiecewiseMotion, float]:
    """The time-optimal jerk-limited rest-to-rest move (ruckig), as a motion and its duration.
    Limits in rad/s, rad/s², rad/s³; sampled every ``dt_s`` into a C² spline."""
    for name, v in (("v_max", v_max), ("a_max", a_max), ("j_max", j_max)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be > 0, got {v}")
    inp = InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [0.0], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [move_rad], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [v_max], [a_max], [j_max]
    traj = Trajectory(1)
    result = Ruckig(1).calculate(inp, traj)
    if result not in (Result.Working, Result.Finished):
        raise ValueError(f"ruckig could not plan the move: {result}")
    t = np.arange(0.0, traj.duration + dt_s, dt_s)
    pos = np.array([traj.at_time(min(ti, traj.duration))[0][0] for ti in t])
    spline = CubicSpline(t0_s + t, pos, bc_type="clamped")
    return PiecewiseMotion.from_ppoly(spline), float(traj.duration)


def shaped_reference(shaper: Shaper, move_rad: float, t_end_s: float) -> tuple[np.ndarray,
                                                                               np.ndarray]:
    """(t, reference) every Ts: a step of ``move_rad`` just after t = 0 through ``shaper``."""
    t = np.arange(0.0, t_end_s + shaper.ts_s / 2, shaper.ts_s)
    u = np.full(t.size, move_rad)
    u[0] = 0.0  # at rest at t = 0; the target jumps just after
    return t, shaper.filter(u, initial=0.0)


@dataclass(frozen=True)
class StepperReport:
    """Where the motor could not follow its reference: the largest lag [rad], and how long
    the speed or acceleration limit was active [s]."""

    max_lag_rad: float
    speed_limited_s: float
    accel_limited_s: float


@numba.njit(cache=True)
def _track(target, step, v_max, a_max, dt):
    """AccelStepper's rule per 1 ms: accelerate at a_max up to v_max towards the target, and
    decelerate so as to stop on it. Returns the continuous position and the limit counters."""
    x, v = target[0], 0.0
    pos = np.empty(target.size)
    speed_lim = 0
    accel_lim = 0
    for k in range(target.size):
        goal = target[k]
        d = goal - x
        v_stop = np.sign(d) * np.sqrt(2.0 * a_max * abs(d))  # the speed that can still stop
        v_want = max(-v_max, min(v_max, v_stop)) if abs(d) >= step / 2 else 0.0
        if abs(v_stop) > v_max and abs(v) >= v_max * (1 - 1e-9):
            speed_lim += 1
        dv = v_want - v
        if abs(dv) > a_max * dt:
            accel_lim += 1
            dv = np.sign(dv) * a_max * dt
        v += dv
        x += v * dt  # x ← x + v·dt
        if abs(goal - x) < step / 2 and abs(v) <= 2.0 * a_max * dt:
            x, v = goal, 0.0
        pos[k] = x
    return pos, speed_lim, accel_lim


def stepper(t_ref: np.ndarray, ref_rad: np.ndarray, v_max: float, a_max: float,
            steps_per_rev: int = STEPS_PER_REV, dt_s: float = 1e-3
            ) -> tuple[PiecewiseMotion, StepperReport]:
    """What the stage does with a reference held between its samples (the firmware hands each
    100 Hz sample, rounded to whole steps, to the stepper library): AccelStepper's rule, run
    every ``dt_s``. The motion handed to the simulation is the stage's path sampled on the
    reference's grid as a C² spline; whole steps (0.036°) are far above the belt's bandwidth,
    so the staircase itself is not simulated. ``report`` says where the motor lagged."""
    step = 2 * math.pi / steps_per_rev
    t = np.arange(t_ref[0], t_ref[-1] + dt_s / 2, dt_s)
    idx = np.clip(np.searchsorted(t_ref, t + 1e-12, side="right") - 1, 0, len(t_ref) - 1)
    target = np.round(ref_rad[idx] / step) * step
    pos, speed_lim, accel_lim = _track(target, step, v_max, a_max, dt_s)
    lag = float(np.max(np.abs(pos - ref_rad[idx])))
    report = StepperReport(lag, speed_lim * dt_s, accel_lim * dt_s)
    coarse = np.interp(t_ref, t, pos)
    return sampled(t_ref, coarse, kind="cubic"), report
