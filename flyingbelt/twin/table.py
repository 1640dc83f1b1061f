"""The twin's table per strategy: markdown (for a terminal and the README) and CSV."""

from __future__ import annotations

import math
from dataclasses import astuple, fields

from flyingbelt.twin.metrics import MAX_LAG_S, TwinMetrics

HEAD = ("strategy", "firmware", "facing rms [°]", "facing p95 [°]", "α − ε2 rms [°]",
        "α − ε2 peak [°]", "twist rms [°]", "twist peak [°]", "nutation rms [°]",
        "nutation peak [°]", "lag [s]", "turn latency [s]", "slack cable [s]")


def _cell(v) -> str:
    if isinstance(v, str):
        return v
    return "–" if math.isnan(v) else f"{v:.3g}" if abs(v) < 100 else f"{v:.0f}"


def rows(runs) -> list[tuple]:
    """(strategy, firmware, the metrics...) per strategy run."""
    return [(r.metrics.strategy, r.firmware, *astuple(r.metrics)[1:]) for r in runs.values()]


def markdown(runs) -> str:
    """One row per strategy (and belt); a lag at the end of the searched range as "≥ 5"."""
    lag = HEAD.index("lag [s]")
    lines = ["| " + " | ".join(HEAD) + " |", "|" + "---|" * len(HEAD)]
    for row in rows(runs):
        cells = [_cell(v) for v in row]
        if row[lag] >= MAX_LAG_S:
            cells[lag] = f"≥ {MAX_LAG_S:g}"
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def csv(runs) -> str:
    names = ["strategy", "firmware", *[f.name for f in fields(TwinMetrics)][1:]]
    out = [",".join(names)]
    out += [",".join(v if isinstance(v, str) else repr(float(v)) for v in row)
            for row in rows(runs)]
    return "\n".join(out) + "\n"
