"""The coefficient files the app uploaded: ``shaper.xml`` (on the board now) and
``shaper_previous.xml`` (the one before it), so that one click restores the previous set.
Before the first upload the previous set is the firmware's built-in default (a strategy)."""

from __future__ import annotations

import base64
import os
from pathlib import Path

from flyingbelt.device.strategies import default_strategy
from flyingbelt.device.strategy_files import load_coefficients, save_strategy
from flyingbelt.moves.strategy import MoveStrategy
from flyingbelt.shaping import Shaper
from flyingbelt.shaping.coeffs import crc32_of_taps, save_xml, to_xml


def download_link(shaper: Shaper, name: str = "shaper.xml") -> str:
    """An HTML link that downloads the shaper's XML (nothing is written on the server)."""
    data = base64.b64encode(to_xml(shaper).encode()).decode()
    return (f'<a download="{name}" href="data:application/xml;base64,{data}" '
            f'class="fb-download">Download {name} (CRC {crc32_of_taps(shaper.taps):08x})</a>')


class CoefficientFiles:
    def __init__(self, folder: str | Path) -> None:
        self.active = Path(folder) / "shaper.xml"
        self.previous = Path(folder) / "shaper_previous.xml"

    def previous_shaper(self) -> tuple[Shaper | MoveStrategy, str]:
        """The set to restore and its description."""
        if self.previous.exists():
            strategy = load_coefficients(self.previous)
            what = f"the previous file ({self.previous.name})"
            return (strategy.shapers[0] if len(strategy.shapers) == 1 else strategy), what
        return default_strategy(), "the firmware's built-in default"

    def uploaded(self, shaper: Shaper | MoveStrategy) -> None:
        """Record a verified upload: the active file becomes the previous one."""
        if self.active.exists():
            os.replace(self.active, self.previous)
        if isinstance(shaper, Shaper):
            save_xml(shaper, self.active)
        else:
            save_strategy(shaper, self.active)
