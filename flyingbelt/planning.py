"""Motion profiles for the rotor, and the stepper layer that turns a reference into motion.

* ``shortest_path``: the firmware's limiter (§III) — a target wraps every 360° and is reached the
  shortest way from the previous one, clamped to the stage's range.
* ``constant_velocity``: a rate limiter (the paper's "linear position rate change limiter").
* ``s_curve``: the jerk-limited 3rd-degree piecewise polynomial, computed by ruckig.
* ``shaped_reference``: a step (or any sampled reference) through a ``Shaper``.
* ``stepper``: what the stage does with a reference (maximum speed, acceleration, integer steps)
  — the firmware's follower (``mode="follow"``, the default) or AccelStepper's ``moveTo`` chase
  (``mode="chase"``, the paper's firmware) — with a report of where it could not follow.

The board's own arithmetic, bit for bit (``flyingbelt.device.board_model`` runs them tick by
tick):

* ``limit_steps``: the firmware's limiter in steps — the target nearest to the previous one,
  unless that is more than a turn from the stage (its whole-step position p), then the nearest
  to p; then the range clamp.
* ``rebase_turns``: the whole turns the firmware subtracts at the end of a tick when |p| ≥ rev
  and the range is unlimited (so step counts stay within ±2 rev over months of turning).
* ``follower_next``: one tick of the firmware's follower with its float32 speed.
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
#: The limiter's default range [steps]: "unlimited" (re-basing is on only with this range).
UNLIMITED_STEPS = 1e12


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


@numba.njit(cache=True)
def limit_steps(target_deg: float, previous_steps: float, position_steps: float,
                min_steps: float = -UNLIMITED_STEPS, max_steps: float = UNLIMITED_STEPS,
                steps_per_rev: int = STEPS_PER_REV) -> float:
    """The firmware's limiter (``fb::Limiter::apply``) in its own double arithmetic:
    s = raw + k·rev with k = floor((q − raw)/rev + 0.5), the shortest way round from the previous
    target q (a circling visitor is followed however far the shaped stage lags); if that is more
    than a turn from the stage's position p, the same from p (no wind-up); then moved by whole
    turns into [min, max] and clamped [steps]."""
    rev = float(steps_per_rev)
    raw = target_deg * rev / 360.0
    s = raw + math.floor((previous_steps - raw) / rev + 0.5) * rev
    if abs(s - position_steps) > rev:
        s = raw + math.floor((position_steps - raw) / rev + 0.5) * rev
    if s > max_steps:
        s -= rev * math.ceil((s - max_steps) / rev)
    if s < min_steps:
        s += rev * math.ceil((min_steps - s) / rev)
    if s > max_steps:
        s = max_steps
    if s < min_steps:
        s = min_steps
    return s


@numba.njit(cache=True)
def rebase_turns(position_steps: int, steps_per_rev: int = STEPS_PER_REV,
                 unlimited: bool = True) -> int:
    """The whole turns k the firmware re-bases away at the end of a tick: k = trunc(p / rev)
    when |p| ≥ rev and the range is unlimited, else 0. The board then subtracts k·rev from the
    stage's position, the limited target, every FIR history sample (float32) and the last shaped
    output, and adds k to ``turns``."""
    if not unlimited or -steps_per_rev < position_steps < steps_per_rev:
        return 0
    k = abs(position_steps) // steps_per_rev  # toward zero, as C's integer division
    return k if position_steps > 0 else -k


@numba.njit(cache=True)
def _braking_speed_board(distance, dt, accel):
    h = 0.5 * accel * dt
    return -h + math.sqrt(h * h + 2.0 * accel * abs(distance))


@numba.njit(cache=True)
def _quantised(e, position, hist, step, within_speed, rest_minus_smooth, v_max, accel, dt,
               braking):
    """The follower's quantised rule (follower.h): the last tick tracked (the stage is on its
    target ``hist[2]``), the stage's whole-step rate changes by at most a·dt² + 2 steps per
    tick, and the smooth reference keeps the limits itself (its step ``step``, the last one
    ``hist[1]``), so the rounded increment is tracked. ``hist`` = [last smooth, last step, last
    target (NaN after a fallback), last position]; ``braking`` is the braking speed in the
    arithmetic in use. It can stop where it ends, within half a step of the rounded rest."""
    dv_max = accel * dt
    da = dv_max * dt * (1 + 1e-6)
    return (np.isfinite(step) and np.isfinite(hist[1]) and position == hist[2] and within_speed
            and abs(e - (position - hist[3])) <= da + 2.0 and abs(step) <= v_max * dt
            and abs(step - hist[1]) <= da
            and abs(step) / dt <= braking(abs(rest_minus_smooth) + 0.5, dt, accel) + dv_max)


@numba.njit(cache=True)
def follower_next(v, target, position, rest, dt32, v_max32, accel32, smooth, hist):
    """One tick of ``fb::Follower::next`` with the firmware's types: ``v``, ``dt32``,
    ``v_max32``, ``accel32`` are float32, the rest double; ``smooth`` is the unrounded shaped
    reference (NaN: unknown) and ``hist`` the follower's float64 history [last smooth, last
    step, last target if that tick tracked, last position], updated in place (NaN at boot and
    after homing). Returns (new float32 speed, 1 if the tick fell back to the trapezoid else
    0)."""
    dt = np.float64(dt32)
    accel = np.float64(accel32)
    v_max = np.float64(v_max32)
    v64 = np.float64(v)
    e = target - position
    v_track = e / dt
    dv_max = accel * dt
    can_stop = abs(v_track) <= _braking_speed_board(rest - target, dt, accel) + dv_max
    within_speed = abs(v_track) <= v_max
    step = smooth - hist[0]
    track = (within_speed and abs(v_track - v64) <= dv_max * (1 + 1e-6) and can_stop) or \
        _quantised(e, position, hist, step, within_speed, rest - smooth, v_max, accel, dt,
                   _braking_speed_board)
    hist[0], hist[1], hist[2], hist[3] = smooth, step, target if track else np.nan, position
    if track:
        return np.float32(v_track), 0
    want = _braking_speed_board(e, dt, accel)
    want = want if want < v_max else v_max
    want = want if e >= 0 else -want
    dv = want - v64
    dv = dv_max if dv > dv_max else (-dv_max if dv < -dv_max else dv)
    return np.float32(v64 + dv), 1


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
    """Where the stage could not follow its reference: the largest lag [rad] (behind the
    reference one tick earlier for the follower, behind the reference for the chase), and how
    long a speed or acceleration limit shaped the motion [s]."""

    max_lag_rad: float
    limited_s: float


@numba.njit(cache=True)
def _braking_speed(distance, dt, accel):
    """The largest speed that stops within ``distance`` losing accel·dt per tick."""
    h = 0.5 * accel * dt
    return -h + np.sqrt(h * h + 2.0 * accel * abs(distance))


@numba.njit(cache=True)
def _follow(target, rest, v_max, a_max, dt, smooth):
    """The firmware's follower (``fb::Follower``), one speed per tick on whole-step positions:
    track (reach this tick's target by the next) where that keeps the limits and can still
    stop on ``rest``, or where the last tick tracked and the smooth reference (``smooth``,
    NaN: unknown) keeps the limits itself (follower.h's quantised rule); else a trapezoid step
    towards the target. Positions at the tick ends."""
    x, v = target[0], 0.0
    pos = np.empty(target.size + 1)
    pos[0] = x
    limited = 0
    hist = np.full(4, np.nan)  # last smooth, last step, last target if tracked, last position
    for k in range(target.size):
        p = np.floor(x + 0.5)  # the board reports whole steps
        e = target[k] - p
        v_track = e / dt
        dv_max = a_max * dt
        can_stop = abs(v_track) <= _braking_speed(rest[k] - target[k], dt, a_max) + dv_max
        within_speed = abs(v_track) <= v_max
        step = smooth[k] - hist[0]
        track = (within_speed and abs(v_track - v) <= dv_max * (1 + 1e-6) and can_stop) or \
            _quantised(e, p, hist, step, within_speed, rest[k] - smooth[k], v_max, a_max, dt,
                       _braking_speed)
        hist[0], hist[1], hist[2], hist[3] = smooth[k], step, target[k] if track else np.nan, p
        if track:
            v = v_track
        else:
            limited += 1
            want = min(_braking_speed(e, dt, a_max), v_max)
            want = want if e >= 0 else -want
            v += max(-dv_max, min(dv_max, want - v))
        x += v * dt
        pos[k + 1] = x
    return pos, limited


@numba.njit(cache=True)
def _chase(target, step, v_max, a_max, dt):
    """AccelStepper's ``moveTo`` + ``run`` per 1 ms: accelerate at a_max up to v_max towards
    the target, and decelerate so as to stop on it. Returns the position and the limited count."""
    x, v = target[0], 0.0
    pos = np.empty(target.size)
    limited = 0
    for k in range(target.size):
        goal = target[k]
        d = goal - x
        v_stop = np.sign(d) * np.sqrt(2.0 * a_max * abs(d))  # the speed that can still stop
        v_want = max(-v_max, min(v_max, v_stop)) if abs(d) >= step / 2 else 0.0
        dv = v_want - v
        if abs(dv) > a_max * dt or abs(v_stop) > v_max:
            limited += 1
        if abs(dv) > a_max * dt:
            dv = np.sign(dv) * a_max * dt
        v += dv
        x += v * dt  # x ← x + v·dt
        if abs(goal - x) < step / 2 and abs(v) <= 2.0 * a_max * dt:
            x, v = goal, 0.0
        pos[k] = x
    return pos, limited


def follow_steps(target_steps: np.ndarray, rest_steps: np.ndarray, v_max_steps_s: float,
                 a_max_steps_s2: float, ts_s: float = 0.01,
                 smooth_steps: np.ndarray | None = None) -> tuple[np.ndarray, int]:
    """The firmware's follower on whole-step targets, one per tick, from rest at the first
    target: the stage's positions at the tick ends [steps] and the ticks that fell back.
    ``smooth_steps`` is the unrounded reference the targets were rounded from (the board's
    shaped output); without it only the exact tracking rule applies (as when homing)."""
    target = np.asarray(target_steps, dtype=float)
    smooth = np.full(target.size, np.nan) if smooth_steps is None else \
        np.asarray(smooth_steps, dtype=float)
    if smooth.shape != target.shape:
        raise ValueError(f"smooth_steps has shape {smooth.shape}, the targets {target.shape}")
    pos, limited = _follow(target, np.asarray(rest_steps, dtype=float), float(v_max_steps_s),
                           float(a_max_steps_s2), float(ts_s), smooth)
    return pos[1:], int(limited)


def stepper(t_ref: np.ndarray, ref_rad: np.ndarray, v_max: float, a_max: float,
            steps_per_rev: int = STEPS_PER_REV, mode: str = "follow",
            rest_rad: np.ndarray | None = None, dt_s: float = 1e-3
            ) -> tuple[PiecewiseMotion, StepperReport]:
    """What the stage does with a reference sampled every tick (the firmware hands each 100 Hz
    sample, rounded to whole steps, to the motion layer). ``mode="follow"`` is the firmware's
    follower: constant speed per tick, so the motion is exactly piecewise linear; ``rest_rad``
    is where each tick's motion will end (the FIR's input; default: the reference's last value).
    ``mode="follow_rounded"`` is the same follower without its quantised rule (the rounded
    reference alone must keep the limits, as before it had one: for comparisons).
    ``mode="chase"`` is AccelStepper's rule, run every ``dt_s`` and splined on the ticks."""
    if mode not in ("follow", "follow_rounded", "chase"):
        raise ValueError(f"mode must be 'follow', 'follow_rounded' or 'chase', got {mode!r}")
    step = 2 * math.pi / steps_per_rev
    ticks = np.round(np.asarray(ref_rad) / step)
    ts = float(t_ref[1] - t_ref[0])
    if mode != "chase":
        rest = np.full(ticks.size, ticks[-1]) if rest_rad is None else \
            np.round(np.asarray(rest_rad) / step)
        smooth = np.asarray(ref_rad, dtype=float) / step if mode == "follow" else None
        pos, limited = follow_steps(ticks, rest, v_max / step, a_max / step, ts, smooth)
        lag = float(np.max(np.abs(pos - ticks))) * step
        t = np.append(t_ref, t_ref[-1] + ts)
        path = np.concatenate([[ticks[0]], pos]) * step
        return sampled(t, path, kind="linear"), StepperReport(lag, limited * ts)
    t = np.arange(t_ref[0], t_ref[-1] + dt_s / 2, dt_s)
    idx = np.clip(np.searchsorted(t_ref, t + 1e-12, side="right") - 1, 0, len(t_ref) - 1)
    pos, limited = _chase(ticks[idx] * step, step, v_max, a_max, dt_s)
    lag = float(np.max(np.abs(pos - ref_rad[idx])))
    coarse = np.interp(t_ref, t, pos)
    return sampled(t_ref, coarse, kind="cubic"), StepperReport(lag, limited * dt_s)
