"""The firmware's over-the-air update on the virtual board, over its serial link: the lines
``flyingbelt.fleet.ota`` builds are the ones the firmware answers, its SHA-256 is hashlib's, a
power cut at any point of an update leaves a board that boots (the old image unless the new
one was validated), a corrupted image is refused, a trial that never answers rolls back."""

import hashlib
import random

import pytest

from flyingbelt.device import DeviceError
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.board import BoardLink
from flyingbelt.fleet.ota import CHUNK_BYTES, image_version, make_image, ota_lines, parse_os

NEW = make_image("2.0.0", bytes(range(256)) * 4)


class Board:
    """A virtual board with its flash in a folder, and a link to it; power_cut() kills it."""

    def __init__(self, folder):
        self.vb = VirtualBoard(flash=folder / "belt.flash", lockstep=True, link=folder / "tty")
        self.vb.start()
        self.link = BoardLink(self.vb.port, timeout_s=2.0)
        self.link.open()

    def send(self, text: str) -> str:
        return self.link.exchange(text)

    def os(self) -> dict:
        return parse_os(self.send("OS"))

    def power_cut(self) -> None:
        self.link.close()
        self.vb.proc.kill()
        self.vb.proc.wait()
        self.vb.proc = None
        self.vb.start()
        self.link.open()

    def reopen(self) -> None:  # after OR: the board restarted on the same port
        self.link.open()

    def close(self) -> None:
        self.link.close()
        self.vb.stop()


@pytest.fixture
def board(tmp_path):
    b = Board(tmp_path)
    yield b
    b.close()


def test_lines_and_replies_agree(board):
    factory = board.os()
    assert factory["slot"] == "0" and factory["boot"] == "valid"
    lines = ota_lines(NEW, "2.0.0")
    assert board.send(lines[0]) == tp.line("OK", "OB", len(NEW), 1)
    for k, text in enumerate(lines[1:-1]):
        end = min(len(NEW), (k + 1) * CHUNK_BYTES)
        assert board.send(text) == tp.line("OK", "OC", k * CHUNK_BYTES, end)
    assert board.send(lines[-1]) == tp.line("OK", "OE", 1, hashlib.sha256(NEW).hexdigest()[:16])
    assert board.send(tp.line("OR")) == tp.line("OK", "OR", 1, "2.0.0")
    board.reopen()
    assert board.os() == {"slot": "1", "version": "2.0.0", "boot": "trial", "received": "0"}
    assert board.send(tp.line("OV")) == tp.line("OK", "OV", 1)
    board.power_cut()
    assert board.os()["version"] == image_version(NEW) == "2.0.0"


def test_sha256_is_hashlibs(board):
    """OE accepts an image only when the board's SHA-256 of it equals the announced one:
    images of every length modulo the 64-byte block, and a few long ones."""
    rng = random.Random(7)
    bodies = [*range(0, 70), 1000, 4097, 12345]
    for n in bodies:
        image = make_image("3.0.0", rng.randbytes(n))
        replies = [board.send(x) for x in ota_lines(image, "3.0.0")]
        assert replies[-1] == tp.line("OK", "OE", 1, hashlib.sha256(image).hexdigest()[:16])
    assert board.send(tp.line("OA")) == tp.line("OK", "OA")
    assert board.send(tp.line("OR")).startswith("ERR 27 OTA_STATE OR")


def test_corrupted_image_is_refused(board):
    factory = board.os()
    bad = bytearray(NEW)
    bad[700] ^= 0x04
    replies = [board.send(x) for x in ota_lines(bytes(bad), "2.0.0",
                                                 sha256=hashlib.sha256(NEW).hexdigest())]
    assert all(r.startswith("OK") for r in replies[:-1])
    assert replies[-1].startswith("ERR 26 SHA OE")
    assert board.send(tp.line("OR")).startswith("ERR 27 OTA_STATE OR")
    board.power_cut()
    assert board.os() == factory


LINES = [*ota_lines(NEW, "2.0.0"), tp.line("OR"), tp.line("OV")]
N_OC = len(LINES) - 4


@pytest.mark.parametrize("cut", [0, 1, 2, N_OC // 2, N_OC, N_OC + 1, N_OC + 2, N_OC + 3])
def test_power_cut_anywhere_boots(board, cut):
    """The power goes after `cut` lines (N_OC + 1: after the last chunk, + 2: after OE, + 3:
    after OR, before OV), the board is power-cycled twice: it boots, the factory image unless
    the new one had been validated; a complete update works afterwards."""
    factory = board.os()["version"]
    for text in LINES[:cut]:
        reply = board.send(text)
        assert reply.startswith("OK"), reply
        if text.startswith("OR"):
            board.reopen()
    for _ in range(2):
        board.power_cut()
        st = board.os()
        assert st["version"] == factory and st["boot"] in ("valid", "rolled_back")
    for text in LINES:
        assert board.send(text).startswith("OK")
        if text.startswith("OR"):
            board.reopen()
    board.power_cut()
    assert board.os() == {"slot": "1", "version": "2.0.0", "boot": "valid", "received": "0"}


def test_image_that_never_answers_rolls_back(board):
    """A firmware of another project boots on trial but does not speak the protocol: it is
    never validated, and the next power-on runs the old image again."""
    factory = board.os()["version"]
    other = make_image("6.6.6", b"\x00" * 100, project="someone-else")
    assert all(board.send(x).startswith("OK") for x in ota_lines(other, "6.6.6"))
    assert board.send(tp.line("OR")).startswith("OK OR 1 6.6.6")
    board.link.close()
    silent = BoardLink(board.vb.port, timeout_s=0.3)
    with pytest.raises(DeviceError, match="no handshake"):
        silent.open()
    board.power_cut()  # (a cut before the restart's boot loader ran: the trial boots again)
    board.power_cut()
    assert board.os() == {"slot": "0", "version": factory, "boot": "rolled_back",
                          "received": "0"}
