"""Over-the-air firmware update: the lines (firmware/MQTT.md) and a simulated board-side store.

The store models what the ESP32 does with two OTA slots and app roll-back: an image is written
into the **inactive** slot only, its SHA-256 is checked before the slot is marked bootable,
the first boot of a new image is a trial, and a trial that crashes or is not validated (``OV``)
before the next reboot rolls back. The store is files (one per slot and an ``otadata`` record
written atomically), so a process killed at any point leaves what a power cut would.

The real firmware does not implement this yet; this is the design, ready to be wired.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

from flyingbelt.fleet.topics import (
    E_OTA_STATE,
    E_SHA,
    NAMES,
    PayloadError,
    checked_line,
    line,
)

CHUNK_BYTES = 64             # per OC line: 128 hex digits, the line stays under 200 bytes
SLOT_BYTES = 1_966_080       # an ESP32 4 MB flash: two 1.875 MiB app slots
MAGIC = b"FBFW"              # image header: MAGIC, 16-byte version, then the program
OTA_COMMANDS = ("OB", "OC", "OE", "OA", "OR", "OV")
_ARGS, _RANGE = 4, 5         # the serial protocol's codes for bad arguments and ranges


def make_image(version: str, body: bytes = b"") -> bytes:
    """A simulated firmware image (the header the simulated boot loader checks)."""
    return MAGIC + version.encode("ascii")[:16].ljust(16, b"\0") + body


def ota_lines(image: bytes, version: str, sha256: str | None = None) -> list[str]:
    """OB, the OC chunks and OE for one image (``sha256`` overrides the digest: a forgery)."""
    digest = sha256 or hashlib.sha256(image).hexdigest()
    out = [line("OB", len(image), digest, version)]
    for off in range(0, len(image), CHUNK_BYTES):
        out.append(line("OC", off, image[off:off + CHUNK_BYTES].hex()))
    out.append(line("OE"))
    return out


def _ok(*fields) -> str:
    return line("OK", *fields)


def _err(code: int, cmd: str, message: str) -> str:
    name = NAMES.get(code, {_ARGS: "ARGS", _RANGE: "RANGE"}.get(code, "ERR"))
    return line("ERR", code, name, cmd, message)


@dataclass(frozen=True)
class Boot:
    slot: int
    version: str
    rolled_back: bool


class SimulatedOtaStore:
    """Two slots in ``directory`` (``slot0.bin``, ``slot1.bin``, ``otadata.json``)."""

    def __init__(self, directory: str | Path, factory_version: str = "factory") -> None:
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)
        if not self._otadata_path.exists():
            (self.dir / "slot0.bin").write_bytes(make_image(factory_version, b"\x00" * 256))
            self._save({"active": 0, "trial": False, "trial_boots": 0,
                        "slots": [self._describe(0, factory_version), None]})
        self._begin: tuple[int, str, str] | None = None  # size, sha256, version (RAM only)
        self._received = 0
        self.running = self.boot()

    # -- otadata: written whole and atomically (the ESP32 keeps two copies with a CRC) -----
    @property
    def _otadata_path(self) -> Path:
        return self.dir / "otadata.json"

    def _load(self) -> dict:
        return json.loads(self._otadata_path.read_text())

    def _save(self, doc: dict) -> None:
        tmp = self._otadata_path.with_suffix(".tmp")
        tmp.write_text(json.dumps(doc))
        os.replace(tmp, self._otadata_path)

    def _slot_path(self, k: int) -> Path:
        return self.dir / f"slot{k}.bin"

    def _describe(self, k: int, version: str) -> dict:
        return {"version": version,
                "sha256": hashlib.sha256(self._slot_path(k).read_bytes()).hexdigest()}

    def _intact(self, k: int, doc: dict) -> bool:
        meta = doc["slots"][k]
        p = self._slot_path(k)
        if meta is None or not p.exists():
            return False
        return hashlib.sha256(p.read_bytes()).hexdigest() == meta["sha256"]

    def _starts(self, k: int) -> bool:
        """Does the program in slot k come up? (the simulation: a valid header)"""
        return self._slot_path(k).read_bytes()[:4] == MAGIC

    # -- the boot loader ---------------------------------------------------------------------
    def boot(self) -> Boot:
        """Power on: a trial image that already had its trial boot rolls back; an image that
        is damaged or does not start is never run when the other slot can run."""
        doc = self._load()
        k, rolled = doc["active"], False
        if doc["trial"]:
            doc["trial_boots"] += 1
            if doc["trial_boots"] > 1 or not (self._intact(k, doc) and self._starts(k)):
                k, rolled = 1 - k, True
                doc.update(active=k, trial=False, trial_boots=0)
        if not (self._intact(k, doc) and self._starts(k)):
            k, rolled = 1 - k, True
            doc.update(active=k, trial=False, trial_boots=0)
        if not (self._intact(k, doc) and self._starts(k)):
            raise RuntimeError("no bootable firmware in either slot")  # never reached: a test
        self._save(doc)
        self._begin, self._received = None, 0
        self.running = Boot(k, doc["slots"][k]["version"], rolled)
        return self.running

    @property
    def inactive(self) -> int:
        return 1 - self.running.slot

    # -- the OTA lines -------------------------------------------------------------------------
    def handle(self, text: str) -> str:
        """One OTA line (checksummed) → its reply line."""
        try:
            fields = checked_line(text)
        except PayloadError as e:
            return _err(e.code, "-", str(e))
        cmd, args = fields[0], fields[1:]
        handler = getattr(self, f"_cmd_{cmd.lower()}", None) if cmd in OTA_COMMANDS else None
        if handler is None:
            return _err(3, cmd[:8], "unknown OTA command")
        return handler(args)

    def _erase_inactive(self) -> None:
        doc = self._load()
        doc["slots"][self.inactive] = None  # first the record, then the data
        self._save(doc)
        self._slot_path(self.inactive).write_bytes(b"")

    def _cmd_ob(self, args: list[str]) -> str:
        if len(args) != 3 or not args[0].isdigit() or len(args[1]) != 64 or not all(
                c in "0123456789abcdef" for c in args[1]) or not 1 <= len(args[2]) <= 16:
            return _err(_ARGS, "OB", "OB <size> <sha256 in lower-case hex> <version>")
        size = int(args[0])
        if self._load()["trial"]:  # the inactive slot is the fallback of the trial
            return _err(E_OTA_STATE, "OB", "a trial boot is running: validate it (OV) first")
        if not 0 < size <= SLOT_BYTES:
            return _err(_RANGE, "OB", f"size must be 1..{SLOT_BYTES} bytes")
        self._erase_inactive()
        self._begin, self._received = (size, args[1], args[2]), 0
        return _ok("OB", size, self.inactive)

    def _cmd_oc(self, args: list[str]) -> str:
        if self._begin is None:
            return _err(E_OTA_STATE, "OC", "no OB before this chunk")
        if len(args) != 2 or not args[0].isdigit():
            return _err(_ARGS, "OC", "OC <offset> <hex>")
        try:
            data = bytes.fromhex(args[1])
        except ValueError:
            return _err(_ARGS, "OC", "chunk is not hex")
        off = int(args[0])
        if off != self._received or not 0 < len(data) <= CHUNK_BYTES or \
                off + len(data) > self._begin[0]:
            return _err(E_OTA_STATE, "OC", f"expected offset {self._received}, ≤ {CHUNK_BYTES} "
                                           "bytes within the announced size")
        with open(self._slot_path(self.inactive), "ab") as f:
            f.write(data)
        self._received += len(data)
        return _ok("OC", off, self._received)

    def _cmd_oe(self, args: list[str]) -> str:
        if self._begin is None or self._received != self._begin[0]:
            return _err(E_OTA_STATE, "OE", "the image is not complete")
        _size, sha, version = self._begin
        self._begin = None
        got = hashlib.sha256(self._slot_path(self.inactive).read_bytes()).hexdigest()
        if got != sha:
            self._erase_inactive()
            return _err(E_SHA, "OE", "SHA-256 of the image differs; slot erased, nothing changed")
        doc = self._load()
        doc["slots"][self.inactive] = {"version": version, "sha256": sha}
        self._save(doc)
        return _ok("OE", self.inactive, sha[:16])

    def _cmd_oa(self, args: list[str]) -> str:
        self._begin = None
        self._erase_inactive()
        return _ok("OA")

    def _cmd_or(self, args: list[str]) -> str:
        doc = self._load()
        k = self.inactive
        if self._begin is not None or doc["slots"][k] is None:
            return _err(E_OTA_STATE, "OR", "no complete, verified image to boot")
        doc.update(active=k, trial=True, trial_boots=0)
        self._save(doc)
        b = self.boot()
        return _ok("OR", b.slot, b.version, "rolled_back" if b.rolled_back else "trial")

    def _cmd_ov(self, args: list[str]) -> str:
        doc = self._load()
        if not doc["trial"]:
            return _err(E_OTA_STATE, "OV", "no trial boot to validate")
        doc.update(trial=False, trial_boots=0)
        self._save(doc)
        return _ok("OV", self.running.slot)
