"""The client's logic against a serial peer in Python (no firmware): resynchronisation,
matched replies, checksums, the handshake's retries, checks before sending."""

import numpy as np
import pytest

from flyingbelt.device import BeltClient, DeviceError, LinkError, ProtocolError
from flyingbelt.device.client import HandshakeError, NotABoardError
from flyingbelt.device.fake import ContractBoard, line
from flyingbelt.device.protocol import checksum, decode
from flyingbelt.shaping.shaper import Shaper


def client(board: ContractBoard, timeout_s: float = 0.2) -> BeltClient:
    return BeltClient("fake-port", timeout_s=timeout_s, opener=board.opener).open()


def hellos(board: ContractBoard) -> list[bytes]:
    return [x for x in board.lines if x.startswith(b"HELLO")]


def test_decode_refuses_every_single_bit_flip_of_a_reply():
    good = line("OK STATUS state=RUN crc=7eb21245 taps=474")
    assert decode(good).fields[1] == "crc=7eb21245"
    body = good[: good.index(b"*")]
    for i in range(len(body)):
        for bit in range(7):
            bad = bytearray(good)
            bad[i] ^= 1 << bit
            if bad[i] in (0x2A, 0x0A, 0x0D) or bad[i] < 0x20:
                continue  # a new '*', or a line ending: not the same line any more
            with pytest.raises(ProtocolError):
                decode(bytes(bad))
    with pytest.raises(ProtocolError, match="checksum"):
        decode(line("OK T 5", good=False))


def test_a_reply_with_a_bad_checksum_is_skipped_not_believed():
    board = ContractBoard()
    belt = client(board)
    board.before["STATUS"] = [line("OK STATUS state=RUN crc=deadbeef taps=1", good=False)]
    st = belt.status()
    assert (st["crc"], st["taps"]) == ("7eb21245", "474")
    assert belt.skipped == 1


def test_replies_to_other_commands_and_noise_are_skipped_and_counted():
    board = ContractBoard()
    belt = client(board)
    board.before["STATUS"] = [line("OK T 41"), line("OK HOME"), b"rst:0x1 (POWERON_RESET)\n",
                              b"\x00\xff\xfe\n", line("ERR 10 BUSY T home first")]
    assert belt.status()["state"] == "IDLE"
    assert belt.skipped == 5
    board.before["T"] = [line("OK T 7")]  # a stale frame's reply: not ours (we send seq 1)
    belt.target(10.0)
    assert belt.skipped == 6 and belt.seq == 1


def test_more_stray_lines_than_the_bound_is_a_link_error():
    board = ContractBoard()
    belt = client(board)
    board.before["STATUS"] = [line("OK T 1")] * 11
    with pytest.raises(LinkError, match="answered something else"):
        belt.request(line("STATUS")[:-1] + b"\n", retry=False)


def test_open_resynchronises_past_a_half_line_and_boot_noise():
    noise = b"\x00ets Jun  8 2016 00:22:57\r\nrst:0x1 (POWERON_RESET)\r\nOK T 3*1"
    board = ContractBoard(half_line=b"T 12 4.5", noise=noise)
    belt = client(board)
    assert belt.board.tick_us == 10000 and belt.board.maxtaps == 4096
    assert board.port.written.startswith(b"\n")  # ends the half line before anything else
    hello = f"HELLO 1*{checksum('HELLO 1'):02X}".encode()
    assert hellos(board) == [hello]  # intact, first try
    assert belt.skipped == 0 and belt.drained >= len(noise)


@pytest.mark.parametrize("dropped", [1, 2])
def test_the_handshake_is_tried_three_times(dropped):
    board = ContractBoard()
    board.drop["HELLO"] = dropped
    belt = client(board, timeout_s=0.05)
    assert belt.board is not None and len(hellos(board)) == dropped + 1


def test_a_silent_port_gives_up_after_three_handshakes():
    board = ContractBoard()
    board.drop["HELLO"] = 5
    with pytest.raises(HandshakeError, match="3 tries"):
        client(board, timeout_s=0.05)
    assert len(hellos(board)) == 3


def test_something_else_answering_hello_is_refused():
    with pytest.raises(NotABoardError, match="not a flyingbelt board"):
        client(ContractBoard(name="grbl"))


@pytest.mark.parametrize(("ts", "n", "tick_us", "maxtaps", "says"), [
    (0.005, 474, 10000, 4096, "--ts 0.01"),
    (1e-9, 474, 10000, 4096, "Ts = 1e-09 s"),
    (5000.0, 474, 10000, 4096, "Ts = 5000 s"),
    (0.01, 474, 10000, 400, "474 taps exceed the board's limit of 400"),
    (0.01, 474, 20000, 4096, "20 ms tick"),
    (0.005, 474, None, 4096, "10 ms tick"),  # a board that does not say runs 10 ms
])
def test_a_shaper_the_board_cannot_run_is_refused_before_sending(ts, n, tick_us, maxtaps, says):
    board = ContractBoard(tick_us=tick_us, maxtaps=maxtaps)
    belt = client(board)
    with pytest.raises(DeviceError, match=says.replace("(", r"\(").replace(".", r"\.")):
        belt.upload(Shaper(np.full(n, 1.0 / n), ts))
    assert not [x for x in board.lines if x[:2] in (b"UB", b"UC", b"UE")]


def test_a_fitting_shaper_is_sent_whole():
    board = ContractBoard()
    belt = client(board)
    n = 40
    board.status.update(taps=str(n))
    shaper = Shaper(np.full(n, 1.0 / n), 0.01)
    from flyingbelt.shaping.coeffs import crc32_of_taps

    board.status.update(crc=f"{crc32_of_taps(shaper.taps):08x}")
    assert belt.upload(shaper) == crc32_of_taps(shaper.taps)
    sent = [x[:2] for x in board.lines if x[:2] in (b"UB", b"UC", b"UE")]
    assert sent == [b"UB", b"UC", b"UC", b"UC", b"UE"]


def test_every_connection_is_a_new_session_whose_frames_start_at_one():
    board = ContractBoard()
    belt = BeltClient("fake-port", timeout_s=0.2, opener=board.opener)
    for _ in range(2):
        with belt:
            belt.stream([10.0, 20.0, 30.0], paced=False)
    frames = [x.split(b"*")[0].split()[1] for x in board.lines if x.startswith(b"T ")]
    assert frames == [b"1", b"2", b"3"] * 2
    kinds = [x[:1] for x in board.lines if x[:1] in (b"H", b"T")]
    assert kinds == [b"H", b"T", b"T", b"T"] * 2  # HELLO before each session's frames


def test_windowed_stream_matches_every_reply_in_order():
    board = ContractBoard()
    belt = client(board)
    board.before["T"] = [line("OK STATUS state=IDLE")]
    assert belt.stream(np.linspace(0, 90, 100), paced=False, window=16) == 100
    frames = [int(x.split(b"*")[0].split()[1]) for x in board.lines if x.startswith(b"T ")]
    assert frames == list(range(1, 101)) and belt.skipped == 1


@pytest.mark.parametrize("bad", [1e30, float("nan"), float("inf"), -36000.5])
def test_a_bad_angle_anywhere_stops_the_stream_before_the_first_frame(bad):
    board = ContractBoard()
    belt = client(board)
    with pytest.raises(ProtocolError, match="row 3"):
        belt.stream([0.0, 1.0, bad, 2.0], paced=False)
    assert not [x for x in board.lines if x.startswith(b"T ")]
    belt.stream([0.0, 36000.0], paced=False)  # the limit itself is allowed
