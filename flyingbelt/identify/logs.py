"""The two log formats, header-checked CSV (degrees at this edge, radians after reading).

* period log — an installer's stopwatch trials, header ``mode,cycles,seconds``:
  ``torsion,10,17.2`` = ten full torsion cycles took 17.2 s.
* time series — header ``t,<signal>[,<signal>...]``: t in seconds, signals in degrees (from a
  camera, an IMU or the encoder); gaps and jittered sampling are allowed, t must increase.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flyingbelt.units import deg2rad

PERIOD_HEADER = ["mode", "cycles", "seconds"]


class LogError(ValueError):
    """A log that cannot be read as it claims to be; the message names the file, row and column."""


@dataclass(frozen=True)
class PeriodTrial:
    mode: str
    cycles: float
    seconds: float


@dataclass(frozen=True)
class TimeSeries:
    """Samples of one or more signals; ``signals`` in radians."""

    t: np.ndarray
    signals: dict[str, np.ndarray]
    source: str = ""

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0])


def _rows(path: Path) -> list[list[str]]:
    try:
        with path.open(newline="", encoding="utf-8") as f:
            rows = [r for r in csv.reader(f) if r and not r[0].lstrip().startswith("#")]
    except FileNotFoundError:
        raise LogError(f"log not found: {path}") from None
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise LogError(f"cannot read log {path}: {e}") from None
    if not rows:
        raise LogError(f"{path}: the log is empty")
    return [[c.strip() for c in r] for r in rows]


def kind_of(path: str | Path) -> str:
    """'period' or 'series', from the header."""
    header = _rows(Path(path))[0]
    if [h.lower() for h in header] == PERIOD_HEADER:
        return "period"
    if header and header[0].lower() == "t":
        return "series"
    raise LogError(f"{path}: unknown header {','.join(header)!r}; expected "
                   f"'{','.join(PERIOD_HEADER)}' or 't,<signal>,...'")


def _number(text: str, path: Path, row: int, col: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise LogError(f"{path}: row {row}, {col} = {text!r} is not a number") from None
    if not math.isfinite(v):
        raise LogError(f"{path}: row {row}, {col} = {text} is not finite")
    return v


def read_period_log(path: str | Path) -> list[PeriodTrial]:
    path = Path(path)
    rows = _rows(path)
    if [h.lower() for h in rows[0]] != PERIOD_HEADER:
        raise LogError(f"{path}: header must be '{','.join(PERIOD_HEADER)}', "
                       f"got '{','.join(rows[0])}'")
    trials = []
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != 3:
            raise LogError(f"{path}: row {i} has {len(r)} fields, expected 3")
        cycles = _number(r[1], path, i, "cycles")
        seconds = _number(r[2], path, i, "seconds")
        if cycles <= 0 or seconds <= 0:
            raise LogError(f"{path}: row {i}: cycles and seconds must be > 0, got {r[1]}, {r[2]}")
        if not r[0]:
            raise LogError(f"{path}: row {i} has no mode name")
        trials.append(PeriodTrial(r[0], cycles, seconds))
    if not trials:
        raise LogError(f"{path}: no trials after the header")
    return trials


def read_time_series(path: str | Path) -> TimeSeries:
    path = Path(path)
    rows = _rows(path)
    header = rows[0]
    if not header or header[0].lower() != "t" or len(header) < 2:
        raise LogError(f"{path}: header must be 't,<signal>[,<signal>...]', "
                       f"got '{','.join(header)}'")
    names = header[1:]
    if len(set(names)) != len(names) or any(not n for n in names):
        raise LogError(f"{path}: signal names must be unique and non-empty: {names}")
    data = np.empty((len(rows) - 1, len(header)))
    for i, r in enumerate(rows[1:], start=2):
        if len(r) != len(header):
            raise LogError(f"{path}: row {i} has {len(r)} fields, expected {len(header)}")
        data[i - 2] = [_number(v, path, i, c) for v, c in zip(r, header, strict=True)]
    if data.shape[0] < 3:
        raise LogError(f"{path}: only {data.shape[0]} samples")
    dt = np.diff(data[:, 0])
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0))
        raise LogError(f"{path}: time is not increasing at row {k + 3} "
                       f"(t = {data[k + 1, 0]} after {data[k, 0]})")
    return TimeSeries(data[:, 0], {n: deg2rad(data[:, j + 1]) for j, n in enumerate(names)},
                      str(path))


def write_time_series(path: str | Path, t: np.ndarray, signals_deg: dict[str, np.ndarray],
                      comment: str = "", digits: int = 5) -> None:
    """Write a time-series log (signals given in degrees)."""
    from flyingbelt.io import atomic_write_text

    lines = [f"# {line}" for line in comment.splitlines()]
    lines.append(",".join(["t", *signals_deg]))
    cols = list(signals_deg.values())
    for k in range(len(t)):
        lines.append(",".join([f"{t[k]:.4f}", *(f"{c[k]:.{digits}f}" for c in cols)]))
    atomic_write_text(Path(path), "\n".join(lines) + "\n")
