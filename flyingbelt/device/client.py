"""``BeltClient``: the host side of the serial link (pyserial).

    with BeltClient(port) as belt:        # opens exclusively, resynchronises, HELLO
        belt.upload("shaper.xml")         # Ts and n checked first; then the CRC and length
        belt.home()
        belt.stream(angles_deg)           # 100 Hz target frames, each acknowledged

What the link promises (firmware/PROTOCOL.md):

* **One owner.** The port is opened exclusively; a second program gets "in use".
* **Resynchronisation.** On every connection the client ends any half line on the board with
  ``"\\n"``, waits until the line is quiet and discards what arrived (boot noise, a reply meant
  for a program that died), then says HELLO (up to 3 tries). HELLO starts a session on the
  board: a staged upload is void and the first frame never counts a gap.
* **Matched replies.** Each reply must name the command sent (``T`` and ``UC`` also echo their
  number) and carry a valid checksum; anything else is skipped (at most 10 lines) and counted in
  ``skipped``.
* **Reconnection.** A port that disappears is reopened for up to ``reconnect_s`` seconds and the
  request sent again after a new handshake — but a pseudo-terminal that now looks like another
  program's terminal is refused without writing to it, and whatever answers HELLO must be a
  flyingbelt board.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import serial

from flyingbelt.device.errors import (
    DeviceError,
    ForeignPortError,
    HandshakeError,
    LinkError,
    NotABoardError,
)
from flyingbelt.device.hello import BoardInfo
from flyingbelt.device.ports import PortInUseError, foreign_terminal, is_pty, open_exclusive
from flyingbelt.device.protocol import (
    PROTOCOL_VERSION,
    ProtocolError,
    Reply,
    answers,
    check_angles,
    decode,
    encode,
    format_angle,
    status_fields,
    upload_lines,
)
from flyingbelt.device.strategy_files import load_coefficients
from flyingbelt.device.strategy_upload import (
    all_taps,
    status_mismatch,
    strategy_upload_lines,
    uploadable_problems,
)
from flyingbelt.moves.strategy import MoveStrategy, single
from flyingbelt.shaping.coeffs import crc32_of_taps
from flyingbelt.shaping.shaper import Shaper
from flyingbelt.units import DEG

#: Lines skipped at most while waiting for one reply.
MAX_SKIP = 10
#: The line counts as quiet after this long without a byte [s].
QUIET_S = 0.05
#: Draining stray bytes stops after this long even if they keep coming [s].
DRAIN_MAX_S = 1.0
HELLO_TRIES = 3


_LINK_FAULTS = (serial.SerialException, OSError, LinkError)


class BeltClient:
    def __init__(self, port: str, baudrate: int = 115200, timeout_s: float = 2.0,
                 reconnect_s: float = 10.0, opener=open_exclusive) -> None:
        if not port:
            raise DeviceError("no port given (use --port or set FLYINGBELT_PORT)")
        self.port, self.baudrate, self.timeout_s = port, baudrate, timeout_s
        self.reconnect_s = reconnect_s
        self.opener = opener  # (port, baudrate, timeout_s) -> a pyserial-like object
        self.seq = 0
        self.ser = None
        self.board: BoardInfo | None = None
        #: the stage's speed and acceleration [rad/s, rad/s²] last sent with LIMITS (None: the
        #: firmware's defaults); uploads are checked against them
        self.stage_limits: tuple[float, float] | None = None
        self.info: list[str] = []
        self.reconnects = 0
        self.skipped = 0  # lines that were not the reply to what was sent
        self.drained = 0  # stray bytes discarded while resynchronising
        self.hello_attempts = 0  # HELLOs the last handshake needed
        self._buf = b""

    # -- connection -----------------------------------------------------------------------
    def open(self) -> BeltClient:
        self._connect()
        self.seq = 0  # a new session: the board expects any first frame (HELLO)
        return self

    def _connect(self) -> None:
        self._refuse_foreign()
        try:
            self.ser = self.opener(self.port, self.baudrate, self.timeout_s)
        except PortInUseError as e:
            raise DeviceError(str(e)) from None
        except (serial.SerialException, OSError) as e:
            raise LinkError(f"cannot open {self.port}: {e}") from None
        self._buf = b""
        try:
            self.hello()
        except BaseException:
            self.close()
            raise

    def _refuse_foreign(self) -> None:
        if not is_pty(self.port) or not os.path.exists(self.port):
            return
        try:
            why = foreign_terminal(self.port)
        except OSError as e:
            raise LinkError(str(e)) from None
        if why:
            raise ForeignPortError(
                f"{self.port} now belongs to another program ({why}); nothing was written "
                "to it. Give the board a stable name (`flyingbelt virtual-board --link PATH`) "
                "or pass its new port")

    def close(self) -> None:
        if self.ser is not None:
            try:
                self.ser.close()
            finally:
                self.ser = None

    def __enter__(self) -> BeltClient:
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()

    def _reopen(self) -> None:
        """Reconnect after a link fault. A bare pty (no stable symlink) that opens but does
        not answer as a flyingbelt board is refused at once, not written to again."""
        self.close()
        bare_pty = is_pty(self.port) and not os.path.islink(self.port)
        deadline = time.monotonic() + self.reconnect_s
        while True:
            try:
                self._connect()
                self.reconnects += 1
                return
            except NotABoardError as e:
                raise NotABoardError(f"{e}; not reconnecting to it") from None
            except ForeignPortError:
                raise
            except DeviceError as e:
                if bare_pty and isinstance(e, HandshakeError):
                    raise ForeignPortError(
                        f"{self.port} opened again but no flyingbelt board answered ({e}); "
                        "not writing to it again") from None
                if time.monotonic() > deadline:
                    raise LinkError(f"{self.port} did not come back within "
                                    f"{self.reconnect_s:g} s ({e})") from None
                time.sleep(0.2)

    # -- lines ----------------------------------------------------------------------------
    def _resync(self) -> None:
        """End any half line on the board, wait for quiet, discard what arrived."""
        self.ser.write(b"\n")
        self._buf = b""
        old = self.ser.timeout
        self.ser.timeout = QUIET_S
        try:
            stop = time.monotonic() + DRAIN_MAX_S
            while time.monotonic() < stop:
                got = self.ser.read(4096)
                if not got:
                    break
                self.drained += len(got)
        finally:
            self.ser.timeout = old

    def _readline(self, deadline: float) -> bytes | None:
        while b"\n" not in self._buf:
            if time.monotonic() > deadline:
                return None
            waiting = self.ser.in_waiting
            chunk = self.ser.read(waiting if waiting > 0 else 1)
            if not chunk and time.monotonic() > deadline:
                return None
            self._buf += chunk
        line, _, self._buf = self._buf.partition(b"\n")
        return line + b"\n"

    def _await(self, line: bytes) -> Reply:
        """The reply to ``line``: lines with a bad checksum, replies to other commands and
        noise are skipped (at most ``MAX_SKIP``) and counted in ``skipped``."""
        what = line.decode("ascii", "replace").strip()
        deadline = time.monotonic() + self.timeout_s
        for _ in range(MAX_SKIP + 1):
            raw = self._readline(deadline)
            if raw is None:
                raise LinkError(f"no reply to {what!r} within {self.timeout_s:g} s from "
                                f"{self.port}")
            try:
                reply = decode(raw)
            except ProtocolError:
                reply = None
            if reply is not None and answers(reply, line):
                return reply
            self.skipped += 1
        raise LinkError(f"no reply to {what!r} from {self.port}: {MAX_SKIP + 1} lines in a "
                        f"row answered something else (last {raw!r})")

    def _exchange(self, line: bytes) -> Reply:
        if self.ser is None:
            raise LinkError(f"{self.port} is not open")
        self.ser.write(line)
        return self._await(line)

    def request(self, line: bytes, retry: bool = True) -> Reply:
        """Send one line, return its reply; raise ``DeviceError`` for an ERR reply. A link
        fault (no reply, the port gone) reconnects and sends the line once more."""
        if self.ser is None:
            self.open()
        try:
            reply = self._exchange(line)
        except _LINK_FAULTS as e:
            if not retry:
                raise LinkError(str(e)) from None
            self._reopen()
            reply = self._exchange(line)
        return self._ok(reply, line)

    @staticmethod
    def _ok(reply: Reply, line: bytes) -> Reply:
        if not reply.ok:
            raise DeviceError(f"the board refused {line.decode().strip()!r}: "
                              f"ERR {reply.code} {reply.text}")
        return reply

    # -- commands -------------------------------------------------------------------------
    def hello(self) -> list[str]:
        """Resynchronise and handshake (up to ``HELLO_TRIES`` times)."""
        line = encode("HELLO", PROTOCOL_VERSION)
        last: Exception | None = None
        for attempt in range(1, HELLO_TRIES + 1):
            self.hello_attempts = attempt
            try:
                self._resync()
                reply = self._exchange(line)
            except _LINK_FAULTS as e:
                last = e
                continue
            if reply.ok:
                self.board = BoardInfo.from_reply(reply, self.port)
                self.info = list(self.board.fields)
                return self.info
            if reply.code == 11:
                raise DeviceError(f"{self.port} speaks another protocol version: ERR "
                                  f"{reply.code} {reply.text}")
            last = DeviceError(f"ERR {reply.code} {reply.text}")
        raise HandshakeError(f"no handshake with {self.port} after {HELLO_TRIES} tries: "
                             f"{last}")

    def status(self) -> dict[str, str]:
        return status_fields(self.request(encode("STATUS")))

    def check_uploadable(self, shaper: Shaper) -> None:
        """Refuse, before anything is sent, a shaper the board cannot run."""
        if self.board is None:
            self.open()
        problems = uploadable_problems(single(shaper), self.board, self.stage_limits)
        if problems:
            raise DeviceError("cannot upload this shaper: " + "; ".join(problems))

    def upload(self, shaper: Shaper | MoveStrategy | str | Path) -> int:
        """Upload and commit a shaper or a move-aware strategy (a ``Shaper``, a
        ``MoveStrategy`` or a coefficient file); returns the CRC-32 of all its taps after
        checking that the board reports the same set. A link fault mid-upload reconnects (HELLO
        voids the staged part) and starts again from the beginning, once."""
        if isinstance(shaper, (str, Path)):
            shaper = load_coefficients(shaper)
        if isinstance(shaper, MoveStrategy):
            if len(shaper.shapers) > 1:
                return self._upload_strategy(shaper)
            shaper = shaper.shapers[0]  # one class: the single shaper's upload (any board)
        self.check_uploadable(shaper)
        self._send_upload(upload_lines(shaper.taps, shaper.ts_s))
        st = self.status()
        crc = crc32_of_taps(shaper.taps)
        if int(st["crc"], 16) != crc or int(st["taps"]) != shaper.n:
            raise DeviceError(f"upload not verified: the board has crc {st['crc']} and "
                              f"{st['taps']} taps, expected {crc:08x} and {shaper.n}")
        return crc

    def _upload_strategy(self, strategy: MoveStrategy) -> int:
        if self.board is None:
            self.open()
        problems = uploadable_problems(strategy, self.board, self.stage_limits)
        if problems:
            raise DeviceError("cannot upload this strategy: " + "; ".join(problems))
        self._send_upload(strategy_upload_lines(strategy))
        wrong = status_mismatch(strategy, self.status())
        if wrong:
            raise DeviceError("upload not verified: the board reports " + ", ".join(wrong))
        return crc32_of_taps(all_taps(strategy))

    def _send_upload(self, lines: list[bytes]) -> None:
        """Every line acknowledged; a link fault reopens (HELLO voids the staged part) and
        sends them all again, once."""
        for attempt in (0, 1):
            try:
                for line in lines:
                    self._ok(self._exchange(line), line)
                return
            except _LINK_FAULTS:
                if attempt:
                    raise
                self._reopen()

    def home(self, timeout_s: float = 60.0) -> None:
        self.request(encode("HOME"))
        deadline = time.monotonic() + timeout_s
        while (st := self.status())["state"] == "HOMING":
            if time.monotonic() > deadline:
                raise DeviceError(f"homing did not finish within {timeout_s:g} s")
            time.sleep(0.05)
        if st["state"] != "IDLE":
            raise DeviceError(f"homing failed: the board is {st['state']} (hall sensor?)")

    def set_idle(self, angle_deg: float, delay_s: float) -> None:
        self.request(encode("IDLE", format_angle(angle_deg), f"{delay_s:.3f}"))

    def set_limits(self, min_deg: float, max_deg: float, speed_deg_s: float,
                   accel_deg_s2: float) -> None:
        self.request(encode("LIMITS", f"{min_deg:.4f}", f"{max_deg:.4f}", f"{speed_deg_s:.4f}",
                            f"{accel_deg_s2:.4f}"))
        self.stage_limits = (speed_deg_s * DEG, accel_deg_s2 * DEG)

    def stop(self) -> None:
        self.request(encode("STOP"))

    def target(self, angle_deg: float) -> None:
        """One target frame (T seq angle)."""
        text = format_angle(angle_deg)  # refused before the frame is counted
        self.seq += 1
        self.request(encode("T", self.seq, text))

    def stream(self, angles_deg: Iterable[float], rate_hz: float = 100.0,
               paced: bool = True, window: int = 1) -> int:
        """Send targets at ``rate_hz`` (``paced=False``: as fast as acknowledged, for a
        lock-stepped virtual board; ``window`` > 1 then writes that many frames before reading
        their replies); returns the number of frames sent."""
        if isinstance(angles_deg, (list, tuple, np.ndarray)):
            check_angles(angles_deg)  # the whole sequence, before the first frame
        if window > 1:
            if paced:
                raise ValueError("window > 1 needs paced=False")
            return self._stream_windowed(angles_deg, window)
        period = 1.0 / rate_hz
        t_next = time.perf_counter()
        n = 0
        for a in angles_deg:
            if paced:
                delay = t_next - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
                t_next += period
            self.target(float(a))
            n += 1
        return n

    def _stream_windowed(self, angles_deg: Iterable[float], window: int) -> int:
        if self.ser is None:
            self.open()
        n, batch = 0, []
        for a in angles_deg:
            text = format_angle(float(a))
            self.seq += 1
            batch.append(encode("T", self.seq, text))
            if len(batch) == window:
                self._send_batch(batch)
                n += len(batch)
                batch = []
        if batch:
            self._send_batch(batch)
            n += len(batch)
        return n

    def _send_batch(self, lines: list[bytes]) -> None:
        self.ser.write(b"".join(lines))
        replies = [self._await(line) for line in lines]  # all of them, even after an ERR
        for reply, line in zip(replies, lines, strict=True):
            self._ok(reply, line)


def angles_for_move(start_deg: float, stop_deg: float, hold_s: float = 10.0,
                    rate_hz: float = 100.0) -> np.ndarray:
    """A point-to-point move as 100 Hz target frames: the new target held for ``hold_s``
    (the firmware's shaper does the smoothing)."""
    n = round(hold_s * rate_hz)
    out = np.full(n, float(stop_deg))
    out[0] = start_deg
    return out


__all__ = ["BeltClient", "DeviceError", "ForeignPortError", "HandshakeError", "LinkError",
           "NotABoardError", "ProtocolError", "angles_for_move"]
