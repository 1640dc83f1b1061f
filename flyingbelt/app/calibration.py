"""Calibration: the installer's stopwatch trials (or a time-series log) → the belt's modes, with
their intervals and the verdicts in words. The identification is ``flyingbelt.identify``'s."""

from __future__ import annotations

import math
import tempfile
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from flyingbelt.app.fields import FieldError, Limits

if TYPE_CHECKING:  # identify (scipy.stats) is imported on first use: a faster first page
    from flyingbelt.identify import Identification
    from flyingbelt.modes import ModalSet

CYCLES = Limits("cycles", "", 0.5, 1000.0)
SECONDS = Limits("seconds", "s", 0.1, 36000.0)


@dataclass(frozen=True)
class Trial:
    """One stopwatch trial: ``cycles`` full cycles of ``mode`` took ``seconds``."""

    mode: str
    cycles: float
    seconds: float


def check_trial(row: int, mode: str, cycles, seconds) -> Trial:
    """A table row as a ``Trial``; ``FieldError`` naming the row and column otherwise."""
    mode = str(mode).strip()
    if not mode or "," in mode:
        raise FieldError(f"row {row} mode", f"row {row}: give the mode a name (no commas), "
                                            "e.g. swing or torsion")
    try:
        c = CYCLES.check(f"row {row} cycles", cycles)
        s = SECONDS.check(f"row {row} seconds", seconds)
    except FieldError as e:
        raise FieldError(e.field, f"row {row}: {e}") from None
    return Trial(mode, c, s)


def describe(ident: Identification) -> list[str]:
    """Each mode in words: frequency, period and interval (and damping, when measured)."""
    out = []
    for m in ident.modes:
        lo, hi = m.omega_ci
        rel = 100 * max(m.omega - lo, hi - m.omega) / m.omega if math.isfinite(hi) else math.inf
        line = (f"{m.name}: ω = {m.omega:.4f} rad/s (period {2 * math.pi / m.omega:.3f} s), "
                f"95 % interval {lo:.4f}–{hi:.4f} rad/s (±{rel:.2g} %)")
        if m.xi is not None:
            line += f", damping ξ = {m.xi:.4f}"
        out.append(line)
    return out


@dataclass
class Calibration:
    trials: list[Trial] = field(default_factory=list)
    result: Identification | None = None

    def add(self, mode: str, cycles, seconds) -> Trial:
        t = check_trial(len(self.trials) + 1, mode, cycles, seconds)
        self.trials.append(t)
        return t

    def remove(self, index: int) -> None:
        if not 0 <= index < len(self.trials):
            raise FieldError("row", f"there is no row {index + 1}")
        del self.trials[index]

    def period_log(self) -> str:
        """The trials as a period log (``mode,cycles,seconds``), the CLI's format."""
        rows = ["mode,cycles,seconds", *(f"{t.mode},{t.cycles:g},{t.seconds:g}"
                                         for t in self.trials)]
        return "\n".join(rows) + "\n"

    def identify_trials(self) -> Identification:
        if not self.trials:
            raise FieldError("trials", "add stopwatch trials first (three per mode or more)")
        return self._identify("trials.csv", self.period_log().encode())

    def identify_file(self, name: str, data: bytes) -> Identification:
        """A dropped log file (either format)."""
        return self._identify(Path(name).name or "log.csv", data)

    def _identify(self, name: str, data: bytes) -> Identification:
        from flyingbelt.identify import LogError, identify_log

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / name
            path.write_bytes(data)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # they come back as verdicts
                    ident = identify_log(path)
            except (LogError, ValueError) as e:
                raise FieldError("log", str(e).replace(str(path), name)) from None
        if not ident.modes:
            raise FieldError("log", f"{name}: no mode found in the log")
        self.result = ident
        return ident

    def modal_set(self) -> ModalSet:
        """The identified modes, their intervals as bands (for the band-robust design)."""
        if self.result is None:
            raise FieldError("modes", "identify the modes first (Calibrate tab)")
        return self.result.modal_set()
