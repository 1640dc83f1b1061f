"""Over-the-air firmware update: the image and the lines the uploader sends (firmware/MQTT.md).

The board's side is the firmware's (``firmware/core/ota_session.cpp``, the slots through
ESP-IDF's ``esp_ota_*``); the virtual board runs it over two simulated slots and a simulated
boot loader with roll-back. The agent forwards these lines to its board verbatim.

An image is what ESP-IDF flashes into an app slot. ``make_image`` builds the smallest one the
simulated boot loader accepts, laid out as a real one: the image header (magic ``0xE9``), the
``esp_app_desc_t`` at byte 32 (its magic, the version, the project name), the program, and the
SHA-256 of all that appended (ESP-IDF's ``hash_appended``).
"""

from __future__ import annotations

import hashlib
import struct

from flyingbelt.fleet.topics import line

CHUNK_BYTES = 64             # per OC line: 128 hex digits, the line stays under 200 bytes
SLOT_BYTES = 0x1E0000        # an ESP32 4 MB flash, "min_spiffs": two 1.875 MiB app slots
OTA_COMMANDS = ("OB", "OC", "OE", "OA", "OR", "OV", "OS")
PROJECT = "flyingbelt"       # the firmware's project name (esp_app_desc_t.project_name)
_DESC_MAGIC = 0xABCD5432


def make_image(version: str, body: bytes = b"", project: str = PROJECT) -> bytes:
    """A simulated firmware image of ``version`` (an image of another ``project`` boots on the
    virtual board but never answers, as a firmware that does not speak the protocol)."""
    if not 1 <= len(version) <= 16 or not version.isascii():
        raise ValueError(f"version must be 1-16 ASCII characters, got {version!r}")
    header = bytearray(24)
    header[0], header[1], header[23] = 0xE9, 1, 1  # magic, one segment, hash appended
    desc = struct.pack("<II8x32s32s16s16s32s32s80x", _DESC_MAGIC, 0, version.encode(),
                       project.encode()[:31], b"", b"", b"", b"")
    segment = struct.pack("<II", 0, len(desc) + len(body))
    image = bytes(header) + segment + desc + body
    return image + hashlib.sha256(image).digest()


def image_version(image: bytes) -> str:
    """The version an image carries (its ``esp_app_desc_t``)."""
    return image[48:80].split(b"\0", 1)[0].decode("ascii", "replace")


def ota_lines(image: bytes, version: str, sha256: str | None = None) -> list[str]:
    """OB, the OC chunks and OE for one image (``sha256`` overrides the digest: a forgery)."""
    digest = sha256 or hashlib.sha256(image).hexdigest()
    out = [line("OB", len(image), digest, version)]
    for off in range(0, len(image), CHUNK_BYTES):
        out.append(line("OC", off, image[off:off + CHUNK_BYTES].hex()))
    out.append(line("OE"))
    return out


def parse_os(reply: str) -> dict[str, str] | None:
    """``OK OS <slot> <version> <valid|trial|rolled_back> <received>*HH`` → its fields, or
    None for any other reply (a board without OTA answers ``ERR 3``)."""
    fields = reply.split("*", 1)[0].split(" ")
    if fields[:2] != ["OK", "OS"] or len(fields) != 6:
        return None
    return dict(zip(("slot", "version", "boot", "received"), fields[2:], strict=True))
