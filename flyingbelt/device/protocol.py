"""Both sides of the line protocol (firmware/PROTOCOL.md), the host half.

A line is ASCII, at most 200 bytes with its '\\n': ``CMD arg ...*HH`` where HH is the XOR of
every byte before '*', in hex. Commands that move the stage or change what is stored need the
checksum; HELLO, STATUS and STOP may be typed without one in a serial monitor.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np

from flyingbelt.shaping.coeffs import crc32_of_taps

MAX_LINE = 200
CHUNK_TAPS = 16
PROTOCOL_VERSION = 1
#: ``LIMITS`` with a range beyond ±1e12 steps leaves the stage's range unlimited (the board then
#: re-bases whole turns away): twice that, in degrees of the 10 000-step stage.
UNLIMITED_RANGE_DEG = 2e12 * 360.0 / 10_000
#: The largest target angle the board accepts [deg] (a bigger one is refused with ERR 5).
MAX_ANGLE_DEG = 36000.0


class ProtocolError(ValueError):
    """A malformed line, a bad checksum, or a reply that does not fit the protocol."""


def checksum(body: str) -> int:
    x = 0
    for b in body.encode("ascii"):
        x ^= b
    return x


def encode(*fields) -> bytes:
    """One checksummed command line."""
    body = " ".join(str(f) for f in fields)
    line = f"{body}*{checksum(body):02X}\n"
    if len(line) > MAX_LINE:
        raise ProtocolError(f"line of {len(line)} bytes exceeds the limit of {MAX_LINE}")
    return line.encode("ascii")


def format_angle(deg: float) -> str:
    """Degrees for the wire; NaN, ∞ and |deg| > 36000 are refused here already."""
    if not math.isfinite(deg):
        raise ProtocolError(f"angle must be finite, got {deg}")
    if abs(deg) > MAX_ANGLE_DEG:
        raise ProtocolError(f"angle {deg:g} deg is outside ±{MAX_ANGLE_DEG:g} deg")
    return f"{deg:.4f}"


def check_angles(angles_deg, source: str = "angles") -> None:
    """Refuse a whole sequence before anything is sent: the first bad angle is named by its
    row (1-based) and value."""
    a = np.asarray(angles_deg, dtype=float).ravel()
    with np.errstate(invalid="ignore"):
        bad = ~(np.abs(a) <= MAX_ANGLE_DEG)  # NaN compares false, so it is bad too
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ProtocolError(f"{source}: row {i + 1}: angle {a[i]:g} deg is not finite or "
                            f"outside ±{MAX_ANGLE_DEG:g} deg; nothing was sent")


@dataclass(frozen=True)
class Reply:
    ok: bool
    command: str
    fields: list[str]
    code: int = 0
    text: str = ""


def decode(raw: bytes) -> Reply:
    """Parse a reply line (checksum verified)."""
    try:
        line = raw.decode("ascii").rstrip("\r\n")
    except UnicodeDecodeError:
        raise ProtocolError(f"reply is not ASCII: {raw[:40]!r}") from None
    body, star, hh = line.rpartition("*")
    if not star or len(hh) != 2:
        raise ProtocolError(f"reply has no checksum: {line!r}")
    try:
        ok_sum = int(hh, 16) == checksum(body)
    except ValueError:
        ok_sum = False
    if not ok_sum:
        raise ProtocolError(f"reply checksum mismatch: {line!r}")
    parts = body.split(" ")
    if parts[0] == "OK" and len(parts) >= 2:
        return Reply(True, parts[1], parts[2:])
    if parts[0] == "ERR" and len(parts) >= 4:
        return Reply(False, parts[3], parts[4:], int(parts[1]), " ".join(parts[2:3] + parts[4:]))
    raise ProtocolError(f"not a reply: {line!r}")


def status_fields(reply: Reply) -> dict[str, str]:
    return dict(f.split("=", 1) for f in reply.fields if "=" in f)


def command_of(line: bytes) -> tuple[str, str]:
    """The command a request line names and its first argument ("" if none)."""
    body = line.decode("ascii", "replace").strip().split("*", 1)[0]
    parts = body.split()
    return (parts[0] if parts else "", parts[1] if len(parts) > 1 else "")


def answers(reply: Reply, line: bytes) -> bool:
    """Whether ``reply`` is the board's reply to the request ``line``: it names the same
    command (``T`` and ``UC`` also echo their sequence number or index). An ``ERR`` naming
    ``-`` (the board could not parse the line) is taken as the reply to the line just sent."""
    cmd, arg = command_of(line)
    if not reply.ok and reply.command == "-":
        return True
    if reply.command != cmd:
        return False
    if reply.ok and cmd in ("T", "UC"):
        return bool(reply.fields) and reply.fields[0] == arg
    return True


def upload_lines(taps: np.ndarray, ts_s: float) -> list[bytes]:
    """UB, the UC chunks (float32 bit patterns in hex) and UE for one shaper."""
    t32 = np.asarray(taps, dtype="<f4")
    crc = crc32_of_taps(t32)
    lines = [encode("UB", t32.size, f"{crc:08x}", round(ts_s * 1e6))]
    words = [f"{struct.unpack('<I', struct.pack('<f', v))[0]:08x}" for v in t32]
    for i in range(0, len(words), CHUNK_TAPS):
        lines.append(encode("UC", i, "".join(words[i:i + CHUNK_TAPS])))
    lines.append(encode("UE"))
    return lines
