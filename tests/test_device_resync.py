"""Stray bytes on the line do not break the next connection: the client resynchronises
(an empty line, wait for quiet, discard) before its handshake. Against the virtual board."""

import random

import pytest
import serial

from flyingbelt.cli import main
from flyingbelt.device import BeltClient
from flyingbelt.device.virtual import VirtualBoard

GARBAGE = {
    "three bytes of noise": b"\x13\x37z",
    "one NUL": b"\x00",
    "a client that died mid-line": b"T 5 12.5",
    "half an upload chunk": b"UC 0 3c23d70a3c23",
    "a line far over the limit": bytes(random.Random(1).randrange(32, 127) for _ in range(700)),
    "random bytes": bytes(random.Random(2).randrange(256) for _ in range(300)),
}


@pytest.fixture(scope="module")
def board(tmp_path_factory):
    with VirtualBoard(flash=tmp_path_factory.mktemp("b") / "flash.bin", lockstep=True) as vb:
        yield vb


def leave(port: str, garbage: bytes) -> None:
    with serial.Serial(port, 115200, timeout=0.5) as ser:
        ser.write(garbage.replace(b"\n", b""))  # left on the board's line, unread


@pytest.mark.parametrize("what", GARBAGE)
def test_the_next_connection_works_after_garbage(board, what, capsys, monkeypatch):
    leave(board.port, GARBAGE[what])
    with BeltClient(board.port) as belt:
        assert belt.board.maxtaps == 4096
        assert belt.hello_attempts == 1  # resynchronised, not rescued by a retry
        assert belt.status()["state"] in ("STOPPED", "IDLE")
    leave(board.port, GARBAGE[what])
    monkeypatch.setenv("FLYINGBELT_PORT", board.port)
    assert main(["status", "--json"]) == 0, capsys.readouterr().err


def test_replies_nobody_read_are_never_taken_as_answers(board):
    # the virtual board drops what a client left unread when it hangs up; a real board keeps it
    # in its buffers, and the client drains it (a fake peer checks that: test_device_client)
    with serial.Serial(board.port, 115200, timeout=0.5) as ser:
        ser.write(b"STATUS\nHELLO 1\nSTATUS\n")  # three replies left unread
    with BeltClient(board.port) as belt:
        st = belt.status()
        assert st["state"] in ("STOPPED", "IDLE") and belt.skipped == 0
