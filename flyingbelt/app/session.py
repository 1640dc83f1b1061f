"""The connection to one board: a serial port or the simulated ESP32 (the virtual board).

Every exchange goes through one lock, so the live status, the tracking loop and the buttons can
share the link; a failure becomes a message (``BoardError``) and is counted in ``health``.
"""

from __future__ import annotations

import atexit
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from flyingbelt.device import BeltClient, DeviceError, ProtocolError
from flyingbelt.device.protocol import encode
from flyingbelt.planning import STEPS_PER_REV
from flyingbelt.shaping.shaper import Shaper


class BoardError(RuntimeError):
    """The board is not connected, refused a command or did not answer; says which, in words."""


def available_ports() -> list[str]:
    """Serial ports pyserial sees, after the simulated ESP32 (always there)."""
    from serial.tools import list_ports

    from flyingbelt.app.settings import SIMULATED

    return [SIMULATED, *sorted(p.device for p in list_ports.comports())]


def steps_to_deg(steps: float) -> float:
    return float(steps) * 360.0 / STEPS_PER_REV


@dataclass
class LinkHealth:
    ok: int = 0
    failed: int = 0
    last_error: str = ""
    last_ms: float = 0.0

    def words(self, client: BeltClient | None) -> str:
        if client is None:
            return "not connected"
        extra = f", {client.reconnects} reconnects" if getattr(client, "reconnects", 0) else ""
        skipped = getattr(client, "skipped", 0)
        extra += f", {skipped} stray lines skipped" if skipped else ""
        err = f"; last problem: {self.last_error}" if self.last_error else ""
        return f"{self.ok} replies, {self.failed} failed, last {self.last_ms:.0f} ms{extra}{err}"


class Session:
    def __init__(self, flash_path: str | Path | None = None) -> None:
        self.flash_path = flash_path
        self.lock = threading.RLock()
        self.client: BeltClient | None = None
        self.board = None  # the VirtualBoard we started, if any
        self.port = ""
        self.health = LinkHealth()
        atexit.register(self.disconnect)

    @property
    def connected(self) -> bool:
        return self.client is not None

    def connect(self, port: str) -> list[str]:
        """Open ``port`` (or start the simulated ESP32); returns the board's HELLO fields."""
        from flyingbelt.app.settings import SIMULATED

        self.disconnect()
        port = port.strip()
        if not port:
            raise BoardError("choose a port (or the simulated ESP32)")
        with self.lock:
            try:
                if port == SIMULATED:
                    from flyingbelt.device.virtual import VirtualBoard

                    self.board = VirtualBoard(flash=self.flash_path).start()
                    port_path = self.board.port
                else:
                    port_path = port
                self.client = BeltClient(port_path).open()
            except (DeviceError, ProtocolError, RuntimeError, OSError) as e:
                self.disconnect()
                raise BoardError(f"cannot connect to {port}: {e}") from None
            self.port = port
            self.health = LinkHealth()
            return list(self.client.info)

    def disconnect(self) -> None:
        with self.lock:
            if self.client is not None:
                try:
                    self.client.close()
                finally:
                    self.client = None
            if self.board is not None:
                self.board.stop()
                self.board = None
            self.port = ""

    def _call(self, what: str, fn, *args):
        with self.lock:
            if self.client is None:
                raise BoardError(f"{what}: no board connected (Connect tab)")
            t0 = time.perf_counter()
            try:
                out = fn(self.client, *args)
            except (DeviceError, ProtocolError, OSError) as e:
                self.health.failed += 1
                self.health.last_error = f"{what}: {e}"
                raise BoardError(f"{what}: {e}") from None
            self.health.ok += 1
            self.health.last_ms = 1e3 * (time.perf_counter() - t0)
            return out

    # -- commands -----------------------------------------------------------------------
    def status(self) -> dict[str, str]:
        return self._call("status", lambda c: c.status())

    def upload(self, shaper: Shaper) -> int:
        """Upload and verify; returns the CRC-32 the board reports (equal to the file's)."""
        self._call("upload", lambda c: c.upload(shaper))
        return int(self.status()["crc"], 16)

    def home(self) -> None:
        """Start homing; the live status shows HOMING until the hall sensor is found."""
        self._call("home", lambda c: c.request(encode("HOME")))

    def stop(self) -> None:
        self._call("stop", lambda c: c.stop())

    def target(self, angle_deg: float) -> None:
        self._call("target", lambda c: c.target(angle_deg))

    def set_idle(self, angle_deg: float, delay_s: float) -> None:
        self._call("idle", lambda c: c.set_idle(angle_deg, delay_s))

    def set_limits(self, lo_deg: float, hi_deg: float, speed_deg_s: float,
                   accel_deg_s2: float) -> None:
        self._call("limits", lambda c: c.set_limits(lo_deg, hi_deg, speed_deg_s, accel_deg_s2))
