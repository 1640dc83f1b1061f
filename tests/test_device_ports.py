"""One owner per port, and never another program's terminal: the exclusive open, and the
checks before a pseudo-terminal is (re)opened."""

import os
import select
import threading
import time
import tty

import pytest

from flyingbelt.cli import main
from flyingbelt.device import BeltClient, DeviceError, ForeignPortError
from flyingbelt.device.client import NotABoardError
from flyingbelt.device.fake import line
from flyingbelt.device.virtual import VirtualBoard


@pytest.fixture
def board(tmp_path):
    with VirtualBoard(flash=tmp_path / "flash.bin", lockstep=True) as vb:
        yield vb


@pytest.fixture
def terminal():
    """Another program's terminal: a pty in its default (echoing, line) mode; the test holds
    the master side, as a terminal emulator would."""
    master, slave = os.openpty()
    yield master, slave, os.ttyname(slave)
    os.close(master)
    os.close(slave)


def received(master: int, wait_s: float = 0.2) -> bytes:
    out = b""
    while select.select([master], [], [], wait_s)[0]:
        out += os.read(master, 4096)
    return out


def test_a_second_program_gets_in_use(board):
    with BeltClient(board.port) as first:
        with pytest.raises(DeviceError, match="in use by another program"):
            BeltClient(board.port).open()
        assert first.status()["state"] == "STOPPED"  # the owner is undisturbed


def test_the_cli_says_in_use(board, capsys, monkeypatch):
    monkeypatch.setenv("FLYINGBELT_PORT", board.port)
    with BeltClient(board.port):
        assert main(["status"]) == 2
    assert "in use by another program" in capsys.readouterr().err
    assert main(["status"]) == 0  # free again once the owner closed it


def test_a_terminal_is_refused_without_writing_to_it(terminal):
    master, _, name = terminal
    with pytest.raises(ForeignPortError, match="another program"):
        BeltClient(name, timeout_s=0.1).open()
    assert received(master) == b""


def test_reconnecting_to_a_pty_that_became_a_terminal_is_refused_at_once(terminal):
    master, _, name = terminal
    belt = BeltClient(name, timeout_s=0.1, reconnect_s=30)
    t0 = time.monotonic()
    with pytest.raises(ForeignPortError):
        belt._reopen()  # the path the client takes when its board's pty disappeared
    assert time.monotonic() - t0 < 5 and received(master) == b""


def test_a_raw_pty_answering_as_something_else_is_not_a_board(terminal):
    master, slave, name = terminal
    tty.setraw(slave)
    stop = threading.Event()

    def other_program():
        while not stop.is_set():
            if select.select([master], [], [], 0.05)[0] and b"HELLO" in os.read(master, 4096):
                os.write(master, line("OK HELLO 1 marlin 2.1"))

    th = threading.Thread(target=other_program, daemon=True)
    th.start()
    try:
        belt = BeltClient(name, timeout_s=0.3, reconnect_s=30)
        with pytest.raises(NotABoardError, match="not a flyingbelt board"):
            belt._reopen()
    finally:
        stop.set()
        th.join()


def test_a_silent_bare_pty_is_not_written_to_for_the_whole_reconnect_time(terminal):
    master, slave, name = terminal
    tty.setraw(slave)  # raw, so it passes the terminal check, but nothing answers
    belt = BeltClient(name, timeout_s=0.1, reconnect_s=30)
    t0 = time.monotonic()
    with pytest.raises(ForeignPortError, match="no flyingbelt board answered"):
        belt._reopen()
    assert time.monotonic() - t0 < 5
    assert received(master).count(b"HELLO") == 3  # one handshake's tries, no more
