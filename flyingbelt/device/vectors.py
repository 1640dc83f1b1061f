"""Shared test vectors for the FIR: the C++ core (ctest) and ShaperStream (pytest) must both
reproduce ``data/vectors/fir_paper.txt`` bit for bit. Regenerate with
``.venv/bin/python -m flyingbelt.device.vectors``."""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from flyingbelt.io import atomic_write_text
from flyingbelt.params import REPO_ROOT
from flyingbelt.shaping import default_shaper

VECTORS = REPO_ROOT / "data" / "vectors" / "fir_paper.txt"


def _hex(values) -> str:
    return "\n".join(f"{struct.unpack('<I', struct.pack('<f', float(v)))[0]:08x}"
                     for v in np.asarray(values, dtype=np.float32))


def fir_vectors(n_inputs: int = 1500, seed: int = 4):
    """(taps, initial, inputs, outputs), all float32: a 180° step, then a random walk in steps."""
    shaper = default_shaper()
    rng = np.random.default_rng(seed)
    x = np.concatenate([np.zeros(10), np.full(600, 5000.0),
                        5000.0 + np.cumsum(rng.normal(0, 40, n_inputs - 610))])
    initial = np.float32(0.0)
    stream = shaper.stream(initial=float(initial))
    y = stream.run(x.astype(np.float32))
    return shaper.taps.astype(np.float32), np.array([initial]), x.astype(np.float32), y


def text() -> str:
    taps, initial, x, y = fir_vectors()
    return "\n".join([f"taps {taps.size}", _hex(taps), "initial 1", _hex(initial),
                      f"inputs {x.size}", _hex(x), f"outputs {y.size}", _hex(y)]) + "\n"


def write(path: Path = VECTORS) -> None:
    atomic_write_text(path, text())


if __name__ == "__main__":
    write()
