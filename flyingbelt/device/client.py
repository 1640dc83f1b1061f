"""``BeltClient``: the host side of the serial link (pyserial).

    with BeltClient(port) as belt:        # opens, handshakes (HELLO)
        belt.upload("shaper.xml")         # verified: the board's CRC and length must match
        belt.home()
        belt.stream(angles_deg)           # 100 Hz target frames, each acknowledged

A port that disappears (USB unplugged, the board restarting) is reopened for up to
``reconnect_s`` seconds and the request sent again, after a new handshake.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import serial

from flyingbelt.device.protocol import (
    PROTOCOL_VERSION,
    ProtocolError,
    Reply,
    decode,
    encode,
    format_angle,
    status_fields,
    upload_lines,
)
from flyingbelt.shaping.coeffs import crc32_of_taps, load_xml
from flyingbelt.shaping.shaper import Shaper


class DeviceError(RuntimeError):
    """The board refused a command or did not answer; the message says which and why."""


class BeltClient:
    def __init__(self, port: str, baudrate: int = 115200, timeout_s: float = 2.0,
                 reconnect_s: float = 10.0) -> None:
        if not port:
            raise DeviceError("no port given (use --port or set FLYINGBELT_PORT)")
        self.port, self.baudrate, self.timeout_s = port, baudrate, timeout_s
        self.reconnect_s = reconnect_s
        self.seq = 0
        self.ser: serial.Serial | None = None
        self.info: list[str] = []
        self.reconnects = 0

    # -- connection -----------------------------------------------------------------------
    def open(self) -> BeltClient:
        try:
            self.ser = serial.Serial(self.port, self.baudrate, timeout=self.timeout_s)
        except (serial.SerialException, OSError) as e:
            raise DeviceError(f"cannot open {self.port}: {e}") from None
        self.ser.reset_input_buffer()
        self.hello()
        return self

    def close(self) -> None:
        if self.ser is not None:
            self.ser.close()
            self.ser = None

    def __enter__(self) -> BeltClient:
        return self.open()

    def __exit__(self, *exc) -> None:
        self.close()

    def _reopen(self) -> None:
        self.close()
        deadline = time.monotonic() + self.reconnect_s
        while True:
            try:
                self.open()
                self.reconnects += 1
                return
            except DeviceError:
                if time.monotonic() > deadline:
                    raise DeviceError(f"{self.port} did not come back within "
                                      f"{self.reconnect_s:g} s") from None
                time.sleep(0.2)

    def _exchange(self, line: bytes) -> Reply:
        assert self.ser is not None
        self.ser.write(line)
        raw = self.ser.readline()
        if not raw.endswith(b"\n"):
            raise DeviceError(f"no reply to {line.decode().strip()!r} within "
                              f"{self.timeout_s:g} s from {self.port}")
        return decode(raw)

    def request(self, line: bytes, retry: bool = True) -> Reply:
        """Send one line, return its reply; raise ``DeviceError`` for an ERR reply."""
        if self.ser is None:
            self.open()
        try:
            reply = self._exchange(line)
        except (serial.SerialException, OSError, DeviceError):
            if not retry:
                raise
            self._reopen()
            reply = self._exchange(line)
        if not reply.ok:
            raise DeviceError(f"the board refused {line.decode().strip()!r}: "
                              f"ERR {reply.code} {reply.text}")
        return reply

    # -- commands -------------------------------------------------------------------------
    def hello(self) -> list[str]:
        assert self.ser is not None
        reply = self._exchange(f"HELLO {PROTOCOL_VERSION}\n".encode())
        if not reply.ok:
            raise DeviceError(f"handshake refused by {self.port}: ERR {reply.code} {reply.text}")
        self.info = reply.fields
        return self.info

    def status(self) -> dict[str, str]:
        return status_fields(self.request(b"STATUS\n"))

    def upload(self, shaper: Shaper | str | Path) -> int:
        """Upload and commit a shaper (a ``Shaper`` or an XML file); returns its CRC-32 after
        checking that the board reports the same CRC and length."""
        if not isinstance(shaper, Shaper):
            shaper = load_xml(shaper)
        for line in upload_lines(shaper.taps, shaper.ts_s):
            self.request(line, retry=False)
        st = self.status()
        crc = crc32_of_taps(shaper.taps)
        if int(st["crc"], 16) != crc or int(st["taps"]) != shaper.n:
            raise DeviceError(f"upload not verified: the board has crc {st['crc']} and "
                              f"{st['taps']} taps, expected {crc:08x} and {shaper.n}")
        return crc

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

    def stop(self) -> None:
        self.request(b"STOP\n")

    def target(self, angle_deg: float) -> None:
        """One target frame (T seq angle)."""
        self.seq += 1
        self.request(encode("T", self.seq, format_angle(angle_deg)))

    def stream(self, angles_deg: Iterable[float], rate_hz: float = 100.0,
               paced: bool = True) -> int:
        """Send targets at ``rate_hz`` (``paced=False``: as fast as acknowledged, for a
        lock-stepped virtual board); returns the number of frames sent."""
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


def angles_for_move(start_deg: float, stop_deg: float, hold_s: float = 10.0,
                    rate_hz: float = 100.0) -> np.ndarray:
    """A point-to-point move as 100 Hz target frames: the new target held for ``hold_s``
    (the firmware's shaper does the smoothing)."""
    n = round(hold_s * rate_hz)
    out = np.full(n, float(stop_deg))
    out[0] = start_deg
    return out


__all__ = ["BeltClient", "DeviceError", "ProtocolError", "angles_for_move"]
