"""A serial peer in Python, for testing the client's logic without firmware.

``FakeSerial`` stands in for ``serial.Serial``: what the client writes is split into lines and
handed to a responder; what the responder returns becomes readable. ``ContractBoard`` is a
small responder that answers as the serial-link contract says (no reply to an empty line,
matched and checksummed replies, ``tick_us`` in HELLO), with hooks to misbehave: replies
to drop, lines to put before a reply (noise, stale replies, bad checksums).

    board = ContractBoard()
    belt = BeltClient("fake", opener=board.opener).open()
"""

from __future__ import annotations

from collections.abc import Callable

from flyingbelt.device.protocol import checksum

Responder = Callable[[bytes], bytes]


def line(body: str, good: bool = True) -> bytes:
    """A checksummed reply line (``good=False``: with a wrong checksum)."""
    cs = checksum(body) ^ (0 if good else 0x5A)
    return f"{body}*{cs:02X}\n".encode("ascii")


class FakeSerial:
    """The part of ``serial.Serial`` the client uses, wired to ``respond``."""

    def __init__(self, respond: Responder, pending: bytes = b"", timeout: float = 2.0) -> None:
        self.respond = respond
        self.timeout = timeout
        self.is_open = True
        self.written = bytearray()
        self._out = bytearray(pending)
        self._line = bytearray()

    def write(self, data: bytes) -> int:
        if not self.is_open:
            raise OSError(5, "write on a closed port")
        self.written += data
        for b in data:
            if b == 0x0A:
                self._out += self.respond(bytes(self._line))
                self._line.clear()
            else:
                self._line.append(b)
        return len(data)

    @property
    def in_waiting(self) -> int:
        return len(self._out)

    def read(self, size: int = 1) -> bytes:
        if not self.is_open:
            raise OSError(5, "read on a closed port")
        got = bytes(self._out[:size])
        del self._out[:size]
        return got

    def close(self) -> None:
        self.is_open = False


class ContractBoard:
    """Answers the commands the client sends, as the contract says a board does."""

    def __init__(self, tick_us: int | None = 10000, maxtaps: int = 4096, name: str = "flyingbelt",
                 half_line: bytes = b"", noise: bytes = b"") -> None:
        self.tick_us, self.maxtaps, self.name = tick_us, maxtaps, name
        self.half_line = half_line  # what a dead client left on the board's line
        self.noise = noise          # bytes waiting on the host side (boot noise)
        self.before: dict[str, list[bytes]] = {}  # command → lines to send before its reply
        self.drop: dict[str, int] = {}            # command → how many replies to swallow
        self.lines: list[bytes] = []              # every line the board received
        self.status: dict[str, str] = {"state": "IDLE", "crc": "7eb21245", "taps": "474"}
        self.port: FakeSerial | None = None

    def opener(self, port: str, baudrate: int, timeout_s: float) -> FakeSerial:
        self.port = FakeSerial(self.respond, self.noise, timeout_s)
        self.port._line += self.half_line
        self.noise = self.half_line = b""
        return self.port

    def respond(self, raw: bytes) -> bytes:
        self.lines.append(raw)
        text = raw.decode("ascii", "replace").rstrip("\r ")
        if not text.strip():
            return b""  # resynchronisation: an empty line gets no reply
        body, star, hh = text.rpartition("*")
        if not star:
            body = text
        elif not (len(hh) == 2 and hh.upper() == f"{checksum(body):02X}"):
            return line("ERR 1 CHECKSUM - checksum mismatch")
        parts = body.split()
        cmd = parts[0]
        if self.drop.get(cmd, 0) > 0:
            self.drop[cmd] -= 1
            return b""
        return b"".join(self.before.pop(cmd, [])) + self.reply(cmd, parts[1:])

    def reply(self, cmd: str, args: list[str]) -> bytes:
        if cmd == "HELLO":
            tick = f" tick_us={self.tick_us}" if self.tick_us is not None else ""
            return line(f"OK HELLO 1 {self.name} 0.2.0 maxtaps={self.maxtaps} line=200 "
                        f"chunk=16{tick}")
        if cmd == "STATUS":
            return line("OK STATUS " + " ".join(f"{k}={v}" for k, v in self.status.items()))
        if cmd in ("T", "UC"):
            return line(f"OK {cmd} {args[0]}" + (" 16" if cmd == "UC" else ""))
        if cmd in ("HOME", "STOP", "UB", "UE", "IDLE", "LIMITS"):
            return line(" ".join(["OK", cmd, *args]))
        return line(f"ERR 3 UNKNOWN {cmd} unknown command")
