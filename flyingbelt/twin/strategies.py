"""The strategies the twin compares, by name: ``none`` (no shaping: the follower's trapezoid
alone), ``h2`` (the paper's H2 shaper), ``h2_turns`` (turn-robust H2), ``move_aware`` and
``move_aware_direct`` (``flyingbelt.moves.strategy``: two shapers, each target increment routed
by its size). ``NEW`` is the move-aware strategy the table is about."""

from __future__ import annotations

import math

import numpy as np

from flyingbelt.modes import ModalSet
from flyingbelt.moves.strategy import MoveStrategy, move_aware, move_aware_direct, single
from flyingbelt.shaping import Shaper, design
from flyingbelt.shaping.turns import design_for_turns

NAMES = ("none", "h2", "h2_turns", "move_aware", "move_aware_direct")
NEW = "move_aware_direct"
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


def build(name: str, modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15) -> MoveStrategy:
    """The named strategy for ``modes`` (K = 1 for all but the move-aware ones)."""
    check_names([name])
    if name == "none":
        return single(Shaper(np.array([1.0]), ts_s, None, "none"), "none")
    if name == "h2":
        return single(design(modes, ts_s, s_f), "h2")
    if name == "h2_turns":
        return single(design_for_turns(modes, ts_s, s_f, math.pi, 0.02), "h2_turns")
    if name == "move_aware":
        return move_aware(modes, ts_s, s_f)
    return move_aware_direct(modes, ts_s, s_f)
