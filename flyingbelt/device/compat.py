"""Whether a shaper can run on the board: its Ts must be the board's tick and its length within
the board's FIR. Checked at design time (a warning: the file is still useful elsewhere) and
before an upload (refused before anything is sent)."""

from __future__ import annotations

import sys
from typing import TextIO

from flyingbelt.shaping.coeffs import FIRMWARE_MAX_TAPS
from flyingbelt.shaping.shaper import Shaper

#: The board's fixed update period [µs] (the firmware's 100 Hz tick).
BOARD_TICK_US = 10_000


def board_compatibility(shaper: Shaper, tick_us: int = BOARD_TICK_US,
                        maxtaps: int = FIRMWARE_MAX_TAPS) -> list[str]:
    """What keeps ``shaper`` off a board with this tick and FIR size ([] if it fits)."""
    problems = []
    tick_s = tick_us * 1e-6
    if round(shaper.ts_s * 1e6) != tick_us:
        problems.append(
            f"its Ts = {shaper.ts_s:g} s is not the board's {tick_s * 1e3:g} ms tick "
            f"(tick_us={tick_us}); the board would run it at the wrong rate: redesign with "
            f"`flyingbelt design --ts {tick_s:g}`")
    if shaper.n > maxtaps:
        problems.append(
            f"its {shaper.n} taps exceed the board's limit of {maxtaps} taps: design with "
            f"`flyingbelt design --ts {tick_s:g}` (fewer taps for the same duration)")
    return problems


def warn_board_compatibility(shaper: Shaper, path: object = None,
                             file: TextIO | None = None) -> list[str]:
    """Print one warning line per problem (for ``flyingbelt design``); returns them."""
    problems = board_compatibility(shaper)
    what = f"{path}" if path is not None else "this shaper"
    for p in problems:
        print(f"warning: {what} cannot be uploaded to the board: {p}",
              file=file if file is not None else sys.stderr)
    return problems
