"""``BoardModel``: the board in Python, tick for tick and bit for bit — the limiter (the way
round from the last target, within a turn of the stage's whole-step position), the float32 FIR
or the router of K shaper classes (``firmware/core/router.h``: each increment of the limited
target routed by its size [steps] to one class, y = Σ_k h_k * u_k), the follower with its
float32 speed, the simulated stage and the re-basing of whole turns — so that a long run on
the virtual board can be checked step for step.

It models the board *after homing* (the stage at 0, at rest, the FIR's history 0) driven in
lockstep: each target frame is handled, then one 10 ms tick runs. Within a tick the sketch
first lets the stage move at the previous tick's speed, then the core decides this tick's speed
from the position it reads, then re-bases:

    frame:  s ← limit(deg, p)                                  (p = the stage's whole steps)
    tick:   x ← x + v·dt;  p ← round(x);  y ← router(s);  v ← follower(round(y), p, round(s), y)
            |u_j| ≥ rev (class j ≥ 1): whole turns m of u_j and its history move to class 0
            if |p| ≥ rev:  k = trunc(p/rev);  x ← p − k·rev;  s, y −= k·rev, and class 0's
                           level and history, the router's previous target and the
                           follower's last reference and target;  turns += k

``run`` returns, per frame, what the virtual board's ``--trace`` prints: the limited target, the
shaped output and where this tick's speed takes the stage, in unwrapped steps (+ turns·rev).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba
import numpy as np

from flyingbelt.device.protocol import format_angle
from flyingbelt.planning import (
    STEPS_PER_REV,
    UNLIMITED_STEPS,
    follower_next,
    limit_steps,
    rebase_turns,
)
from flyingbelt.shaping.shaper import Shaper, _fir_step

if TYPE_CHECKING:
    from flyingbelt.moves.strategy import MoveStrategy

TICK_S32 = np.float32(np.float32(10000) * np.float32(1e-6))  # the sketch's dt: µs · 1e-6f
RUN, IDLE = 1, 2


@dataclass(frozen=True)
class BoardTrace:
    """Per frame, unwrapped [steps], as the board's ``--trace``: the limiter's output (whole
    steps toward zero), the FIR's output, the stage at the tick's end; and the turns re-based
    away so far."""

    target: np.ndarray
    shaped: np.ndarray
    motor: np.ndarray
    turns: np.ndarray


@numba.njit  # not cached: it calls _fir_step (another file), whose changes a cache misses
def _router_step(taps, ring, offs, heads, levels, edges, prev, x):
    """One tick of the firmware's router (router.cpp): returns (y, the new previous target).
    One class is the FIR fed x itself; else the change since ``prev`` goes whole to the class
    whose edges hold its size, and the class outputs are summed class 0 first (float32)."""
    k_ = heads.size
    if k_ == 1:
        levels[0] = x
        y, heads[0] = _fir_step(taps[offs[0]:offs[1]], ring[offs[0]:offs[1]], heads[0], x)
        return y, x
    d = np.float32(x - prev)
    if d != 0:
        size = abs(d)
        k = 0
        while k + 1 < k_ and size > edges[k]:
            k += 1
        levels[k] = np.float32(levels[k] + d)
        prev = x
    y, heads[0] = _fir_step(taps[offs[0]:offs[1]], ring[offs[0]:offs[1]], heads[0], levels[0])
    for j in range(1, k_):
        yj, heads[j] = _fir_step(taps[offs[j]:offs[j + 1]], ring[offs[j]:offs[j + 1]], heads[j],
                                 levels[j])
        y = np.float32(y + yj)
    return y, prev


@numba.njit  # not cached, as the functions that call it
def _shift_class(ring, offs, levels, j, d):
    for i in range(offs[j], offs[j + 1]):
        ring[i] = np.float32(ring[i] - d)
    levels[j] = np.float32(levels[j] - d)


@numba.njit  # not cached, as the functions that call it
def _level(ring, offs, levels, rev32):
    """Router::level: whole turns of every class j ≥ 1 (level and history) into class 0."""
    for j in range(1, levels.size):
        if abs(levels[j]) >= rev32:
            m = np.float32(np.float32(np.trunc(np.float32(levels[j] / rev32))) * rev32)
            _shift_class(ring, offs, levels, j, m)
            _shift_class(ring, offs, levels, 0, np.float32(-m))


@numba.njit  # not cached: numba's cache would keep a stale copy of the planning rules it calls
def _run(deg, taps, ring, offs, heads, levels, edges, fstate, istate, out):
    """``fstate`` = [x, v, s, y, since, v_max, accel, idle_deg, idle_delay, min, max, dt, prev,
    the follower's history (last shaped output, its last step, last target if that tick
    tracked, last position; NaN: none)],
    ``istate`` = [-, turns, state, limited, rev]; the router's state in ``offs`` (class k's
    taps and history are ``[offs[k], offs[k + 1])``), ``heads``, ``levels``, ``edges`` [steps]
    and ``fstate[12]`` (its previous target). Writes ``out[k] = (s, y, motor, turns)``."""
    x, v, s, y = fstate[0], np.float32(fstate[1]), fstate[2], np.float32(fstate[3])
    since, v_max, accel = np.float32(fstate[4]), np.float32(fstate[5]), np.float32(fstate[6])
    idle_deg, idle_delay = fstate[7], np.float32(fstate[8])
    lo, hi, dt = fstate[9], fstate[10], np.float32(fstate[11])
    turns, state, limited, rev = istate[1], istate[2], istate[3], istate[4]
    prev = np.float32(fstate[12])
    hist = fstate[13:17]  # a view: follower_next updates the board's state in place
    rev32 = np.float32(rev)
    unlimited = lo == -UNLIMITED_STEPS and hi == UNLIMITED_STEPS
    for k in range(deg.size):
        # the frame: the way round from the last target, within a turn of the stage
        s = limit_steps(deg[k], s, math.floor(x + 0.5), lo, hi, rev)
        since = np.float32(0.0)
        state = RUN
        # the tick: the stage moves at the last speed, then the core decides the next one
        x += np.float64(v) * np.float64(dt)
        p = math.floor(x + 0.5)
        if state == RUN:
            since = np.float32(since + dt)
            if since >= idle_delay:
                s = limit_steps(idle_deg, s, p, lo, hi, rev)
                state = IDLE
        y, prev = _router_step(taps, ring, offs, heads, levels, edges, prev, np.float32(s))
        yr = math.floor(abs(np.float64(y)) + 0.5)
        yr = yr if y >= 0 else -yr
        sr = math.floor(abs(s) + 0.5)
        sr = sr if s >= 0 else -sr
        v_new, lim = follower_next(v, yr, p, sr, dt, v_max, accel, np.float64(y), hist)
        v = np.float32(v_new)  # the firmware's follower keeps a float
        limited += lim
        _level(ring, offs, levels, rev32)
        kk = rebase_turns(int(p), rev, unlimited)
        if kk != 0:
            d = kk * rev
            x = np.float64(p - d)
            s -= np.float64(d)
            d32 = np.float32(d)
            _shift_class(ring, offs, levels, 0, d32)
            prev = np.float32(prev - d32)
            y = np.float32(y - d32)
            hist[0] -= np.float64(d)  # Follower::shift: its last reference, target, position
            hist[2] -= np.float64(d)
            hist[3] -= np.float64(d)
            turns += kk
        wrap = np.float64(turns) * rev
        out[k, 0] = np.float64(int(s)) + wrap  # the trace prints int32(s): toward zero
        out[k, 1] = np.float64(y) + wrap
        out[k, 2] = math.floor(x + np.float64(v) * np.float64(dt) + 0.5) + wrap
        out[k, 3] = turns
    fstate[0], fstate[1], fstate[2], fstate[3], fstate[4] = x, v, s, y, since
    fstate[12] = prev
    istate[1], istate[2], istate[3] = turns, state, limited


class BoardModel:
    """The virtual board in lockstep, just after homing, in Python (see the module's doc).
    ``shaper`` is one shaper or a ``MoveStrategy`` (its edges rounded to whole steps, as the
    upload sends them)."""

    def __init__(self, shaper: Shaper | MoveStrategy, v_max_deg_s: float = 180.0,
                 a_max_deg_s2: float = 720.0, idle_deg: float = 0.0, idle_delay_s: float = 30.0,
                 steps_per_rev: int = STEPS_PER_REV) -> None:
        from flyingbelt.device.strategy_files import edges_steps

        self.rev = int(steps_per_rev)
        per_deg = self.rev / 360.0
        shapers = (shaper,) if isinstance(shaper, Shaper) else tuple(shaper.shapers)
        edges = [] if isinstance(shaper, Shaper) else edges_steps(shaper, self.rev)
        self.taps = np.ascontiguousarray(np.concatenate([s.taps for s in shapers]),
                                         dtype=np.float32)
        self.ring = np.zeros(self.taps.size, dtype=np.float32)
        self.offs = np.cumsum([0] + [s.n for s in shapers]).astype(np.int64)
        self.heads = np.zeros(len(shapers), dtype=np.int64)
        self.levels = np.zeros(len(shapers), dtype=np.float32)
        self.edges = np.array([*edges, 0], dtype=np.float32)
        s0 = limit_steps(idle_deg, 0.0, 0.0, -UNLIMITED_STEPS, UNLIMITED_STEPS, self.rev)
        # the firmware converts its float limits to steps in double, then to float
        self._f = np.array([0.0, 0.0, s0, 0.0, 0.0,
                            np.float32(np.float32(v_max_deg_s) * per_deg),
                            np.float32(np.float32(a_max_deg_s2) * per_deg),
                            float(np.float32(idle_deg)), idle_delay_s, -UNLIMITED_STEPS,
                            UNLIMITED_STEPS, TICK_S32, 0.0, np.nan, np.nan, np.nan, np.nan])
        self._i = np.array([0, 0, IDLE, 0, self.rev], dtype=np.int64)

    def run(self, angles_deg, wire: bool = True) -> BoardTrace:
        """Frames (target angles [deg]), one tick each; what the board's trace shows. With
        ``wire`` the angles are first rounded as the client sends them (``format_angle``)."""
        if wire:
            deg = np.array([float(format_angle(float(a))) for a in np.ravel(angles_deg)])
        else:
            deg = np.ascontiguousarray(angles_deg, dtype=np.float64)
        out = np.empty((deg.size, 4))
        _run(deg, self.taps, self.ring, self.offs, self.heads, self.levels, self.edges, self._f,
             self._i, out)
        return BoardTrace(out[:, 0], out[:, 1], out[:, 2], out[:, 3].astype(np.int64))

    @property
    def position(self) -> int:
        """The stage's whole-step position as STATUS reports it (re-based: within ±rev)."""
        return math.floor(self._f[0] + 0.5)

    @property
    def target(self) -> int:
        """STATUS ``target``: the limited target rounded [steps] (re-based)."""
        r = math.floor(abs(self._f[2]) + 0.5)  # lround: half away from zero
        return r if self._f[2] >= 0 else -r

    @property
    def limited_steps(self) -> float:
        """The limiter's last output, the router's input [steps] (re-based, not rounded)."""
        return float(self._f[2])

    @property
    def turns(self) -> int:
        return int(self._i[1])

    @property
    def unwrapped_position(self) -> int:
        return self.position + self.turns * self.rev

    @property
    def limited(self) -> int:
        """Ticks in which the follower fell back to the trapezoid."""
        return int(self._i[3])
