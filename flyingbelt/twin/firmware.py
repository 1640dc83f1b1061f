"""The board at 100 Hz: the targets → the limiter → the shaper → the follower → the stage.

``board="model"`` runs ``device.board_model.BoardModel`` (bit-exact to the firmware) for a
single-shaper strategy. The firmware's FIR holds one shaper, so a move-aware strategy (K > 1)
runs ``RouterStream`` — the router in the firmware's float32 arithmetic — in the FIR's place,
between the same limiter and follower (``router_board``); whole turns are not re-based there
(the stage's position is kept unwrapped: float32 steps stay exact far beyond a 60 s scene).
``board="virtual"`` streams the targets to the real firmware build on its pty (lock-stepped)
and reads the stage from its trace; it too runs single-shaper strategies only, a move-aware one
falls back to ``router_board``. Every function returns the stage at the end of each tick
[steps, unwrapped] and what ran it.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from flyingbelt.device.board_model import TICK_S32, BoardModel
from flyingbelt.device.protocol import format_angle
from flyingbelt.moves.router import RouterStream
from flyingbelt.moves.strategy import MoveStrategy
from flyingbelt.planning import STEPS_PER_REV, UNLIMITED_STEPS, follower_next, limit_steps

V_MAX_DEG_S, A_MAX_DEG_S2 = 180.0, 720.0  # the firmware's defaults
BOARDS = ("model", "virtual")


def wire(angles_rad: np.ndarray) -> np.ndarray:
    """The targets as the client sends them [deg, rounded by ``format_angle``]."""
    return np.array([float(format_angle(math.degrees(float(a)))) for a in angles_rad])


def _round_half_away(x: float) -> float:
    r = math.floor(abs(x) + 0.5)
    return r if x >= 0 else -r


def _fir(strategy: MoveStrategy, rev: int):
    """The shaping stage on steps: the plain float32 FIR for one shaper (as the firmware), the
    router for several (edges in steps)."""
    if len(strategy.shapers) == 1:
        return strategy.shapers[0].stream(0.0)
    edges = [e * rev / (2 * math.pi) for e in strategy.edges_rad]
    return RouterStream(strategy.shapers, edges, initial=0.0)


def router_board(strategy: MoveStrategy, angles_deg: np.ndarray,
                 v_max_deg_s: float = V_MAX_DEG_S, a_max_deg_s2: float = A_MAX_DEG_S2,
                 rev: int = STEPS_PER_REV, shaped: list | None = None) -> np.ndarray:
    """``BoardModel``'s tick with ``RouterStream`` as the FIR (see the module's doc); with one
    shaper, the plain FIR: then it is ``BoardModel`` while no whole turn is re-based. ``shaped``,
    if given, collects (limited target, shaped output) per tick [steps]."""
    per_deg = rev / 360.0
    v_max = np.float32(np.float32(v_max_deg_s) * per_deg)
    accel = np.float32(np.float32(a_max_deg_s2) * per_deg)
    router = _fir(strategy, rev)
    dt = TICK_S32
    x, v, s = 0.0, np.float32(0.0), 0.0
    motor = np.empty(len(angles_deg))
    for k, deg in enumerate(angles_deg):
        s = limit_steps(float(deg), s, math.floor(x + 0.5), -UNLIMITED_STEPS, UNLIMITED_STEPS,
                        rev)
        x += float(v) * float(dt)
        p = math.floor(x + 0.5)
        y = np.float32(router.step(float(np.float32(s))))
        if shaped is not None:
            shaped.append((s, float(y)))
        v, _ = follower_next(v, _round_half_away(float(y)), p, _round_half_away(s), dt, v_max,
                             accel)
        v = np.float32(v)
        motor[k] = math.floor(x + float(v) * float(dt) + 0.5)
    return motor


def virtual_board(strategy: MoveStrategy, angles_deg: np.ndarray) -> np.ndarray:
    """The real firmware (``device.virtual``), lock-stepped: upload, home, stream, trace."""
    from flyingbelt.device import BeltClient
    from flyingbelt.device.virtual import VirtualBoard

    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "trace.csv"
        with VirtualBoard(flash=Path(tmp) / "flash.bin", lockstep=True, trace=trace) as vb, \
                BeltClient(vb.port) as belt:
            belt.upload(strategy.shapers[0])
            belt.home()
            belt.stream(angles_deg, paced=False, window=32)
            belt.status()
        rows = np.genfromtxt(trace, delimiter=",", names=True)[-len(angles_deg):]
    return np.asarray(rows["motor_steps"], dtype=float)


def run_board(strategy: MoveStrategy, angles_rad: np.ndarray, board: str = "model"
              ) -> tuple[np.ndarray, str]:
    """(the stage at each tick's end [steps], what ran it)."""
    if board not in BOARDS:
        raise ValueError(f"unknown board {board!r}: choose from {', '.join(BOARDS)}")
    deg = wire(angles_rad)
    if len(strategy.shapers) > 1:
        return router_board(strategy, deg), "router mirror"
    if board == "virtual":
        return virtual_board(strategy, deg), "virtual board"
    return BoardModel(strategy.shapers[0]).run(deg, wire=False).motor, "BoardModel"


def stage_angle(motor_steps: np.ndarray, rev: int = STEPS_PER_REV) -> np.ndarray:
    """Steps → the rotor's angle α [rad]."""
    return np.asarray(motor_steps, dtype=float) * (2 * math.pi / rev)
