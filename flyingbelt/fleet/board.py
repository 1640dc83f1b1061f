"""One board for an agent: opened and handshaken by ``BeltClient``; a line in, its reply line out
verbatim (so that MQTT carries the board's own reply)."""

from __future__ import annotations

import contextlib
import time

import serial

from flyingbelt.device import BeltClient, DeviceError
from flyingbelt.device.protocol import ProtocolError, decode, status_fields


class BoardLink:
    def __init__(self, port: str, timeout_s: float = 1.0) -> None:
        self.port, self.timeout_s = port, timeout_s
        self.client: BeltClient | None = None
        self.skipped = 0  # lines that were not the reply to what we sent
        self._buf = bytearray()

    @property
    def is_open(self) -> bool:
        return self.client is not None

    def open(self) -> list[str]:
        self.close()
        self._buf = bytearray()
        client = BeltClient(self.port, timeout_s=self.timeout_s, reconnect_s=0.0)
        try:
            client.open()
        except DeviceError:
            raise
        except Exception as e:  # termios.error, SerialException, a reply that is not one
            client.close()
            raise DeviceError(f"cannot open {self.port}: {e}") from None
        self.client = client
        return client.info

    def close(self) -> None:
        if self.client is not None:
            with contextlib.suppress(OSError, serial.SerialException):
                self.client.close()
            self.client = None

    def exchange(self, line: str) -> str:
        """Send one line (without '\\n'); return the board's reply line (without '\\n').
        Lines that are not the reply (noise, a bad checksum, another command's) are skipped,
        at most 10. Raises ``DeviceError`` if the board does not answer; the link is closed."""
        if self.client is None:
            raise DeviceError(f"{self.port} is not open")
        ser = self.client.ser
        command = line.split(" ", 1)[0].split("*", 1)[0]
        try:
            ser.write(line.encode("ascii") + b"\n")
            for _ in range(10):
                raw = self._readline(ser)
                if raw is None:
                    break
                try:
                    reply = decode(raw)
                except ProtocolError:
                    self.skipped += 1
                    continue
                if reply.command in (command, "-"):
                    return raw.decode("ascii").rstrip("\r\n")
                self.skipped += 1
        except (OSError, serial.SerialException) as e:
            self.close()
            raise DeviceError(f"{self.port}: {e}") from None
        self.close()
        raise DeviceError(f"no reply to {command} from {self.port} within {self.timeout_s:g} s")

    def _readline(self, ser) -> bytes | None:
        """One line, read in as few system calls as the bytes arrive in (pyserial's readline
        reads byte by byte); None after the timeout."""
        deadline = time.monotonic() + self.timeout_s
        while b"\n" not in self._buf:
            if time.monotonic() > deadline:
                self._buf.clear()
                return None
            self._buf += ser.read(max(1, ser.in_waiting))
        raw, _, rest = bytes(self._buf).partition(b"\n")
        self._buf = bytearray(rest)
        return raw + b"\n"

    def status(self) -> dict[str, str]:
        return status_fields(decode(self.exchange("STATUS").encode() + b"\n"))


class LoopbackBoard:
    """A stand-in board for scale tests (port ``loopback``): it answers ``T``, ``STATUS``,
    ``IDLE``, ``HOME`` and ``STOP`` at once, counting frames and gaps like the firmware; no
    motion, no shaper. It measures what the fleet costs without the boards."""

    def __init__(self) -> None:
        self.port, self.is_open, self.skipped = "loopback", False, 0
        self.frames = self.gaps = self.last_seq = 0
        self.state = "STOPPED"

    def open(self) -> list[str]:
        self.is_open = True
        return ["1", "flyingbelt", "loopback"]

    def close(self) -> None:
        self.is_open = False

    def exchange(self, line: str) -> str:
        from flyingbelt.fleet.topics import line as make_line

        fields = line.split("*", 1)[0].split(" ")
        cmd = fields[0]
        if cmd == "T":
            seq = int(fields[1])
            if self.frames and seq != self.last_seq + 1:
                self.gaps += seq - self.last_seq - 1 if seq > self.last_seq else 1
            self.frames, self.last_seq, self.state = self.frames + 1, seq, "RUN"
            return make_line("OK", "T", seq)
        if cmd == "STATUS":
            return make_line("OK", "STATUS", "fw=loopback", f"state={self.state}", "pos=0",
                             "target=0", "taps=1", "crc=00000000", f"frames={self.frames}",
                             f"gaps={self.gaps}", "errors=0")
        if cmd == "HOME":
            self.state = "IDLE"
        return make_line("OK", *fields[:1])

    def status(self) -> dict[str, str]:
        return status_fields(decode(self.exchange("STATUS").encode() + b"\n"))
