"""Opening the serial port: one owner at a time, and never another program's terminal.

* ``open_exclusive``: pyserial with ``exclusive=True`` (an advisory ``flock``), so that a second
  ``flyingbelt`` (or any program that locks too) gets a clear "in use" error instead of the two
  interleaving their lines.
* ``foreign_terminal``: whether a pseudo-terminal now looks like someone's terminal (the
  controlling terminal of a session, or echoing in line mode) rather than a board's raw link;
  checked without writing a byte before a bare pty is reopened.
"""

from __future__ import annotations

import errno
import fcntl
import os
import struct
import termios

import serial

#: ``ioctl`` asking for the session that a terminal controls (Linux).
TIOCGSID = getattr(termios, "TIOCGSID", 0x5429)


class PortInUseError(OSError):
    """Another program holds the port."""


def open_exclusive(port: str, baudrate: int, timeout_s: float) -> serial.Serial:
    """The port opened for us alone; ``PortInUseError`` if another program holds it."""
    try:
        return serial.Serial(port, baudrate, timeout=timeout_s, write_timeout=timeout_s,
                             exclusive=True)
    except serial.SerialException as e:
        if e.errno in (errno.EAGAIN, errno.EWOULDBLOCK) or "exclusively lock" in str(e):
            raise PortInUseError(f"{port} is in use by another program (another flyingbelt "
                                 "command, a serial monitor?): close it and try again") from None
        raise


def is_pty(port: str) -> bool:
    return os.path.realpath(port).startswith("/dev/pts/")


def foreign_terminal(port: str) -> str:
    """Why the pty at ``port`` belongs to another program ("" if it looks like a board's raw
    link). Opens it without becoming its controlling terminal and writes nothing."""
    try:
        fd = os.open(port, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    except OSError as e:
        raise OSError(e.errno, f"cannot open {port}: {e.strerror}") from None
    try:
        try:
            sid = struct.unpack("i", fcntl.ioctl(fd, TIOCGSID, b"\0" * 4))[0]
            return f"it is the controlling terminal of session {sid}"
        except OSError:
            pass  # no session: not someone's shell
        lflag = termios.tcgetattr(fd)[3]
        if lflag & (termios.ECHO | termios.ICANON):
            return "it echoes in line mode, like a terminal (a board's link is raw)"
        return ""
    finally:
        os.close(fd)
