"""The strategies the twin compares, by name: ``none`` (no shaping: the follower's trapezoid
alone) and every strategy a board can be given (``flyingbelt.device.strategies``: ``h2``,
``h2_turns`` and the move-aware ones, each target increment routed by its size). ``NEW`` is the
move-aware strategy the table is about."""

from __future__ import annotations

import numpy as np

from flyingbelt.device.strategies import STRATEGIES, build_strategy
from flyingbelt.modes import ModalSet
from flyingbelt.moves.strategy import MoveStrategy, single
from flyingbelt.shaping import Shaper

NAMES = ("none", *STRATEGIES)
NEW = "move_aware_gentle"
DEFAULT = ("none", "h2", "h2_turns", NEW)


def check_names(names) -> tuple[str, ...]:
    names = tuple(names)
    unknown = [n for n in names if n not in NAMES]
    if unknown:
        raise ValueError(f"unknown strategy {', '.join(map(repr, unknown))}: choose from "
                         f"{', '.join(NAMES)}")
    if not names:
        raise ValueError(f"no strategy given: choose from {', '.join(NAMES)}")
    return names


def build(name: str, modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
          weights: tuple[float, ...] | None = None) -> MoveStrategy:
    """The named strategy for ``modes`` (K = 1 for all but the move-aware ones); ``weights``:
    the modes' participations in the belt's α − ε2 (``moves.deflection.participations``)."""
    check_names([name])
    if name == "none":
        return single(Shaper(np.array([1.0]), ts_s, None, "none"), "none")
    return build_strategy(name, modes, ts_s, s_f, weights)
