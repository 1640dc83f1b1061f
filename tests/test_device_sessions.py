"""Sessions on the board as the link contract has them: every connection's HELLO starts afresh
(no gap counted for a new stream, a staged upload void), an empty line gets no reply, and a
writer that never reads does not stop the tick. Skipped on firmware that predates the contract
(its HELLO has no tick_us=)."""

import time

import numpy as np
import pytest
import serial

from flyingbelt.device import BeltClient
from flyingbelt.device.protocol import encode, upload_lines
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.shaping import default_shaper


@pytest.fixture
def homed(tmp_path):
    with VirtualBoard(flash=tmp_path / "flash.bin", lockstep=True) as vb:
        with BeltClient(vb.port) as belt:
            if belt.board.tick_us is None:
                pytest.skip("firmware before the link contract (no tick_us= in HELLO)")
            belt.home()
        yield vb


def status(port):
    with BeltClient(port) as belt:
        return belt.status()


def test_every_new_stream_counts_no_gap(homed):
    rng = np.random.default_rng(1)
    for _ in range(3):  # three programs, one after the other, each streaming from seq 1
        with BeltClient(homed.port) as belt:
            belt.stream(rng.uniform(-180, 180, 50), paced=False)
    st = status(homed.port)
    assert (st["frames"], st["gaps"], st["seq"]) == ("150", "0", "50")


def test_a_gap_within_a_session_is_still_counted(homed):
    with BeltClient(homed.port) as belt:
        belt.stream([10.0, 20.0], paced=False)
        belt.seq += 5  # five frames lost on the way
        belt.target(30.0)
        assert belt.status()["gaps"] == "5"


def test_hello_voids_a_staged_upload(homed):
    lines = upload_lines(default_shaper().taps, 0.01)
    with serial.Serial(homed.port, 115200, timeout=2) as ser:
        for line in lines[:5]:
            ser.write(line)
            ser.readline()
    with BeltClient(homed.port) as belt:
        assert belt.status()["upload"] == "0"


def test_an_empty_line_gets_no_reply_and_changes_nothing(homed):
    before = status(homed.port)
    with serial.Serial(homed.port, 115200, timeout=0.3) as ser:
        ser.write(b"\n \r\n\n")
        assert ser.read(100) == b""
    after = status(homed.port)
    assert after["errors"] == before["errors"]


def test_a_writer_that_never_reads_does_not_stop_the_board(homed):
    n = 20_000  # ~400 kB of frames, ~300 kB of replies nobody reads
    blob = b"".join(encode("T", k + 1, f"{(k % 3600) * 0.1:.1f}") for k in range(n))
    with serial.Serial(homed.port, 115200, timeout=1, write_timeout=10) as ser:
        ser.write(blob)
        ser.flush()
        time.sleep(0.5)
    st = status(homed.port)
    assert st["frames"] == str(n)  # every frame handled: one tick each
    assert int(st["dropped"]) > 0  # the replies that did not fit were dropped and counted
