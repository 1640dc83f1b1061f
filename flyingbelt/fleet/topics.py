"""Topics and payloads of the fleet (firmware/MQTT.md): the serial protocol's lines inside MQTT.

Per belt, under ``<root>/belt/<id>/``:

========  =====  =========  =========================================================
topic     QoS    direction  payload
========  =====  =========  =========================================================
target    0      → belt     ``<t_us> T <seq> <deg>*HH`` (sender's clock, µs)
cmd       1      → belt     ``<req> <line>``: HOME, STOP, IDLE, LIMITS, UB, UC, UE, STATUS
ack       1      belt →     ``<req> <reply line>`` (the board's, or the agent's refusal)
ota       1      → belt     ``<req> OB|OC|OE|OA|OR|OV|OS ...`` (firmware update, ``fleet.ota``)
status    1, r   belt →     JSON; the last will ``{"online": false, ...}``
========  =====  =========  =========================================================

``<req>`` names the request (``[A-Za-z0-9._:-]{1,40}``) so that the requester finds its ack.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from flyingbelt.device.protocol import MAX_LINE, checksum

ROOT = "flyingbelt"
MAX_PAYLOAD = 256  # target, cmd and ota payloads [bytes]: one protocol line + the envelope
MAX_PACKET = 2560  # the broker drops a client sending a larger MQTT packet
MQTT_COMMANDS = ("HOME", "STOP", "IDLE", "LIMITS", "UB", "UC", "UE", "STATUS")

_TOKEN = re.compile(r"[A-Za-z0-9._:-]{1,40}")
_BELT_ID = re.compile(r"[A-Za-z0-9_-]{1,32}")
_PRINTABLE = re.compile(rb"[\x20-\x7e]*")
_HH = re.compile(r"[0-9a-fA-F]{2}")

# refusals by the MQTT layer (the board's own codes 1-11 are in firmware/PROTOCOL.md); 26 and
# 27 are the board's refusals of the OTA lines
E_PAYLOAD, E_TOO_BIG, E_NOT_ALLOWED, E_NO_BOARD, E_STALE, E_BUSY_UPLOAD = 20, 21, 22, 23, 24, 25
E_SHA, E_OTA_STATE = 26, 27
NAMES = {E_PAYLOAD: "PAYLOAD", E_TOO_BIG: "TOO_BIG", E_NOT_ALLOWED: "NOT_ALLOWED",
         E_NO_BOARD: "NO_BOARD", E_STALE: "STALE", E_BUSY_UPLOAD: "UPLOAD_OWNER", E_SHA: "SHA",
         E_OTA_STATE: "OTA_STATE"}


class PayloadError(ValueError):
    """A payload the agent refuses; ``code`` is one of the MQTT layer's error codes."""

    def __init__(self, code: int, message: str) -> None:
        super().__init__(message)
        self.code = code


def check_belt_id(belt: str) -> str:
    if not _BELT_ID.fullmatch(belt):
        raise ValueError(f"belt id must be 1-32 letters, digits, '_' or '-', got {belt!r}")
    return belt


def topic(belt: str, leaf: str, root: str = ROOT) -> str:
    return f"{root}/belt/{check_belt_id(belt)}/{leaf}"


def belt_of(topic_name: str, root: str = ROOT) -> tuple[str, str]:
    """``<root>/belt/<id>/<leaf>`` → (id, leaf)."""
    parts = topic_name.split("/")
    if len(parts) != 4 or parts[0] != root or parts[1] != "belt":
        raise ValueError(f"not a belt topic: {topic_name!r}")
    return parts[2], parts[3]


def line(*fields) -> str:
    """One checksummed protocol line (without the newline)."""
    body = " ".join(str(f) for f in fields)
    return f"{body}*{checksum(body):02X}"


def _text(payload: bytes, limit: int) -> str:
    if len(payload) > limit:
        raise PayloadError(E_TOO_BIG, f"payload of {len(payload)} bytes exceeds {limit}")
    if not _PRINTABLE.fullmatch(payload):  # one C pass (every 100 Hz frame comes here)
        if not payload.isascii():
            raise PayloadError(E_PAYLOAD, "payload is not ASCII")
        raise PayloadError(E_PAYLOAD, "payload has a control character")
    return payload.decode("ascii")


def checked_line(text: str) -> list[str]:
    """The fields of a protocol line whose ``*HH`` checksum is present and right."""
    if len(text) + 1 > MAX_LINE:
        raise PayloadError(E_TOO_BIG, f"line of {len(text) + 1} bytes exceeds {MAX_LINE}")
    body, star, hh = text.rpartition("*")
    if not star or not _HH.fullmatch(hh):
        raise PayloadError(E_PAYLOAD, "the line has no *HH checksum (required over MQTT)")
    if int(hh, 16) != checksum(body):
        raise PayloadError(E_PAYLOAD, "the line's checksum is wrong")
    fields = body.split(" ")
    if not body or "" in fields:
        raise PayloadError(E_PAYLOAD, "empty field (one space between fields)")
    return fields


@dataclass(frozen=True)
class Target:
    t_us: int    # the sender's clock when it was sent [µs since the UNIX epoch]
    seq: int
    deg: float   # degrees: the wire's unit, as over serial
    line: str    # the protocol line, forwarded to the board verbatim


def encode_target(t_us: int, seq: int, deg: float) -> bytes:
    return f"{t_us} {line('T', seq, f'{deg:.4f}')}".encode("ascii")


def parse_target(payload: bytes) -> Target:
    text = _text(payload, MAX_PAYLOAD)
    stamp, _, rest = text.partition(" ")
    if not stamp.isdigit() or len(stamp) > 17:
        raise PayloadError(E_PAYLOAD, f"target must start with the sender's time in µs, got "
                                      f"{stamp[:20]!r}")
    fields = checked_line(rest)
    if fields[0] != "T" or len(fields) != 3 or not fields[1].isdigit():
        raise PayloadError(E_PAYLOAD, "a target is `T <seq> <deg>`")
    try:
        deg = float(fields[2])
    except ValueError:
        raise PayloadError(E_PAYLOAD, f"angle is not a number: {fields[2][:20]!r}") from None
    if not (abs(deg) <= 36000.0):  # also NaN
        raise PayloadError(E_PAYLOAD, f"angle must be finite and within ±36000°, got {deg}")
    seq = int(fields[1])
    if seq >= 2**32:
        raise PayloadError(E_PAYLOAD, f"seq must fit 32 bits, got {seq}")
    return Target(int(stamp), seq, deg, rest)


@dataclass(frozen=True)
class Command:
    req: str
    name: str    # the protocol command, e.g. HOME
    fields: list[str]
    line: str    # forwarded to the board verbatim


def encode_command(req: str, *fields) -> bytes:
    if not _TOKEN.fullmatch(req):
        raise ValueError(f"request id must match [A-Za-z0-9._:-]{{1,40}}, got {req!r}")
    return f"{req} {line(*fields)}".encode("ascii")


def parse_request(payload: bytes, limit: int = MAX_PAYLOAD) -> tuple[str, str]:
    """``<req> <rest>`` → (req, rest); the size and the characters checked."""
    text = _text(payload, limit)
    req, _, rest = text.partition(" ")
    if not _TOKEN.fullmatch(req):
        raise PayloadError(E_PAYLOAD, f"request id must match [A-Za-z0-9._:-]{{1,40}}, got "
                                      f"{req[:40]!r}")
    return req, rest


def parse_command(payload: bytes) -> Command:
    req, rest = parse_request(payload)
    fields = checked_line(rest)
    if fields[0] not in MQTT_COMMANDS:
        raise PayloadError(E_NOT_ALLOWED, f"{fields[0][:12]!r} is not a command over MQTT "
                                          f"(allowed: {', '.join(MQTT_COMMANDS)})")
    return Command(req, fields[0], fields[1:], rest)


def refusal(req: str, code: int, command: str, message: str) -> bytes:
    """The agent's ack for a refused payload, in the board's ERR format."""
    return f"{req} {line('ERR', code, NAMES[code], command, message)}".encode("ascii")


def request_id(payload: bytes) -> str:
    """The request id of a payload, or ``-`` (to address a refusal)."""
    head = payload[:41].split(b" ", 1)[0]
    try:
        req = head.decode("ascii")
    except UnicodeDecodeError:
        return "-"
    return req if _TOKEN.fullmatch(req) else "-"
