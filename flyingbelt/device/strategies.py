"""The strategies a board can be given, by name, and the firmware's built-in default.

    h2                 one H2 shaper for every move (the firmware's single FIR)
    h2_turns           one turn-robust shaper (moves up to 180° leave almost no swing)
    move_aware         H2 up to 60°, a class shaper with a turn node above
    move_aware_direct  H2 up to 60°, the direct 580-tap class above (the fastest 180°)
    move_aware_minimax H2 up to 60°, the minimax class above (robust to ±5 % in the swing)
    move_aware_gentle  H2 up to the largest move the stage follows through it exactly (24.5°
                       for the paper's modes), the gentle class above (the least deflection
                       while turning): the built-in default
    move_aware_swift   H2 up to 60°, the swift class above (every move settles, 180° in
                       5.4 s: the best single move)

``python -m flyingbelt.device.strategies [NAME]`` designs NAME (default: the built-in one)
for the paper's belt and writes ``data/default_strategy.xml`` and, from it, the firmware's
``firmware/core/default_strategy.h`` (``flyingbelt header --strategy FILE`` does the second
step for any strategy file).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable
from pathlib import Path

from flyingbelt.io import atomic_write_text
from flyingbelt.modes import ModalSet
from flyingbelt.moves.strategy import (
    MoveStrategy,
    move_aware,
    move_aware_direct,
    move_aware_gentle,
    move_aware_minimax,
    move_aware_swift,
    single,
)
from flyingbelt.params import REPO_ROOT
from flyingbelt.shaping import design, paper_modes
from flyingbelt.shaping.turns import design_for_turns

# The built-in default: on the twin (the artwork tracking visitors, targets that change mid-move)
# the lowest α − ε2 rms and twist, within 0.3 s of H2's lag; see the README's "Digital twin".
DEFAULT_STRATEGY = "move_aware_gentle"
DEFAULT_FILE = REPO_ROOT / "data" / "default_strategy.xml"
DEFAULT_HEADER = REPO_ROOT / "firmware" / "core" / "default_strategy.h"

#: name → builder(modes, Ts, s_f, weights): ``weights`` are the modes' participations in the
#: belt's α − ε2 (``moves.deflection.participations``), used by the gentle class only.
Builder = Callable[[ModalSet, float, float, "tuple[float, ...] | None"], MoveStrategy]
STRATEGIES: dict[str, Builder] = {
    "h2": lambda m, ts, sf, w: single(design(m, ts, sf), "h2"),
    "h2_turns": lambda m, ts, sf, w: single(design_for_turns(m, ts, sf, math.pi, 0.02),
                                            "h2_turns"),
    "move_aware": lambda m, ts, sf, w: move_aware(m, ts, sf),
    "move_aware_direct": lambda m, ts, sf, w: move_aware_direct(m, ts, sf),
    "move_aware_minimax": lambda m, ts, sf, w: move_aware_minimax(m, ts, sf),
    "move_aware_gentle": lambda m, ts, sf, w: move_aware_gentle(m, ts, sf, weights=w),
    "move_aware_swift": lambda m, ts, sf, w: move_aware_swift(m, ts, sf),
}


def build_strategy(name: str, modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
                   weights: tuple[float, ...] | None = None) -> MoveStrategy:
    """The named strategy for ``modes``; ``weights`` as ``STRATEGIES`` says (without them the
    gentle class weighs every mode's deflection alike)."""
    if name not in STRATEGIES:
        raise ValueError(f"unknown strategy {name!r}; choose one of {', '.join(STRATEGIES)}")
    return STRATEGIES[name](modes, ts_s, s_f, None if weights is None else tuple(weights))


def paper_weights(modes: ModalSet) -> tuple[float, ...]:
    """The paper belt's participations in α − ε2, given to the nearest of ``modes``."""
    from flyingbelt.model.linear import linearize
    from flyingbelt.moves.deflection import participations
    from flyingbelt.params import load_belt

    return participations(linearize(load_belt()), modes)


def default_strategy() -> MoveStrategy:
    """The strategy the firmware runs when nothing is stored (read from its committed file)."""
    from flyingbelt.device.strategy_files import load_coefficients

    return load_coefficients(DEFAULT_FILE)


def design_default(name: str = DEFAULT_STRATEGY) -> MoveStrategy:
    """``name`` designed for the paper's belt: its modes, and its model's participations."""
    modes = paper_modes()
    return build_strategy(name, modes, weights=paper_weights(modes))


def write_default(name: str = DEFAULT_STRATEGY, xml: Path = DEFAULT_FILE,
                  header: Path = DEFAULT_HEADER) -> MoveStrategy:
    from flyingbelt.device.strategy_files import (
        load_coefficients,
        save_strategy,
        strategy_c_header,
    )

    save_strategy(design_default(name), xml)
    strategy = load_coefficients(xml)  # the header is made from what the file holds
    atomic_write_text(header, strategy_c_header(strategy))
    return strategy


if __name__ == "__main__":
    s = write_default(*(sys.argv[1:2] or [DEFAULT_STRATEGY]))
    print(f"{s.name}: {[sh.n for sh in s.shapers]} taps -> {DEFAULT_FILE}, {DEFAULT_HEADER}")
