"""The agent's per-frame checks on their own: the clock offset against a brute-force window
minimum, the payload's characters against a byte-by-byte classification, and which frames reach
the board (each once, in order, none late) on a clock of the test's own."""

from types import SimpleNamespace

import numpy as np
import pytest

from flyingbelt.fleet import agent as agent_module
from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.agent import MAX_AGE_S, BeltAgent, ClockOffset
from flyingbelt.fleet.installation import Belt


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


def test_each_target_reaches_the_board_once_in_order_and_never_late(monkeypatch):
    # a clock of our own (sender and agent share it): each frame sent at ``sent`` and received
    # ``transit`` later. Forwarded: newer than every frame before it and at most MAX_AGE_S
    # slower than the fastest delivery (0.01 s here); everything else is dropped as stale
    clock = [1000.0]
    monkeypatch.setattr(agent_module, "time",
                        SimpleNamespace(time=lambda: clock[0], monotonic=lambda: clock[0]))
    a = BeltAgent(Belt("7", 0.0, 0.0, 0.0), "loopback", "pw")
    assert a._ensure_board()
    frames = [  # (sent [s], transit [s], forwarded?)
        (1000.00, 0.01, True),
        (1000.00, 0.01, False),                  # the same frame again (a duplicate)
        (999.99, 0.03, False),                   # older than the last one (out of order)
        (1000.02, 0.01, True),
        (1000.03, 0.01 + 0.8 * MAX_AGE_S, True),   # slow, but within the age limit
        (1000.50, 0.01 + 1.0, False),            # a second late
        (1001.60, 0.01, True),
    ]
    for k, (sent, transit, _) in enumerate(frames):
        clock[0] = sent + transit
        a._on_target(tp.parse_target(tp.encode_target(round(sent * 1e6), k + 1, 10.0)))
    want = sum(f for _, _, f in frames)
    assert (a.count.forwarded, a.count.stale) == (want, len(frames) - want)
    assert a.board.frames == want
    # the board busy (a command in progress): frames wait in the queue, a late one never joins
    # them (it would push out a good one)
    with a._io:
        for k, (sent, transit) in enumerate([(1002.0, 0.01), (1002.5, 1.01), (1003.6, 0.01)]):
            clock[0] = sent + transit
            a._on_target(tp.parse_target(tp.encode_target(round(sent * 1e6), 100 + k, 10.0)))
    assert [t.seq for t, _, _ in a._targets] == [100, 102]
    assert a.count.stale == len(frames) - want + 1
