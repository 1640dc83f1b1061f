"""The agent's per-frame checks on their own: the clock offset against a brute-force window
minimum, the payload's characters against a byte-by-byte classification."""

import numpy as np
import pytest

from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.agent import ClockOffset


def test_clock_offset_is_the_minimum_over_the_last_30_seconds_with_traffic():
    rng = np.random.default_rng(3)
    off = ClockOffset(30)
    per_second: dict[int, float] = {}  # the smallest delay seen in each second with traffic
    t = 1000.0
    for _ in range(4000):
        t += rng.choice([0.01, 0.3, 2.5], p=[0.9, 0.08, 0.02])  # gaps: seconds without traffic
        d = rng.uniform(0.0005, 0.2)
        per_second[int(t)] = min(per_second.get(int(t), np.inf), d)
        got = off.update(t, d)
        assert got == min(per_second[s] for s in sorted(per_second)[-30:])
    off.reset()
    assert off.update(t + 1, 0.7) == 0.7


def test_each_byte_is_classified_like_its_definition():
    for b in range(256):
        frame = str(10**15).encode() + b" " + tp.line("T", 1, "1.0").encode() + bytes([b])
        with pytest.raises(tp.PayloadError) as e:
            tp.parse_target(frame)  # a byte after the checksum: refused either way
        printable, ascii_ = 0x20 <= b <= 0x7E, b <= 0x7F
        assert ("not ASCII" in str(e.value)) == (not ascii_), b
        assert ("control character" in str(e.value)) == (ascii_ and not printable), b
        assert e.value.code == tp.E_PAYLOAD
