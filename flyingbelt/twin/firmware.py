"""The board at 100 Hz: the targets → the limiter → the shaper (the router of a move-aware
strategy's classes) → the follower → the stage.

``board="model"`` runs ``device.board_model.BoardModel`` (bit-exact to the firmware, its router
included); ``board="virtual"`` uploads the strategy to the real firmware build on its pty
(lock-stepped), streams the targets and reads the stage from its trace. Both return the stage
at the end of each tick [steps, unwrapped] and what ran it.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np

from flyingbelt.device.board_model import BoardModel
from flyingbelt.device.protocol import format_angle
from flyingbelt.moves.strategy import MoveStrategy
from flyingbelt.planning import STEPS_PER_REV

BOARDS = ("model", "virtual")


def wire(angles_rad: np.ndarray) -> np.ndarray:
    """The targets as the client sends them [deg, rounded by ``format_angle``]."""
    return np.array([float(format_angle(math.degrees(float(a)))) for a in angles_rad])


def virtual_board(strategy: MoveStrategy, angles_deg: np.ndarray) -> np.ndarray:
    """The real firmware (``device.virtual``), lock-stepped: upload, home, stream, trace."""
    from flyingbelt.device import BeltClient
    from flyingbelt.device.virtual import VirtualBoard

    with tempfile.TemporaryDirectory() as tmp:
        trace = Path(tmp) / "trace.csv"
        with VirtualBoard(flash=Path(tmp) / "flash.bin", lockstep=True, trace=trace) as vb, \
                BeltClient(vb.port) as belt:
            belt.upload(strategy.shapers[0] if len(strategy.shapers) == 1 else strategy)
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
    if board == "virtual":
        return virtual_board(strategy, deg), "virtual board"
    one = strategy.shapers[0] if len(strategy.shapers) == 1 else strategy
    return BoardModel(one).run(deg, wire=False).motor, "BoardModel"


def stage_angle(motor_steps: np.ndarray, rev: int = STEPS_PER_REV) -> np.ndarray:
    """Steps → the rotor's angle α [rad]."""
    return np.asarray(motor_steps, dtype=float) * (2 * math.pi / rev)
