"""Nagle's algorithm off on a paho client's socket (TCP_NODELAY), now and after every reconnect.

A 100 Hz target frame is ~40 bytes: with Nagle on, a frame written while the previous one is
unacknowledged waits for that ACK (up to the peer's delayed-ACK timer, tens of ms).
"""

from __future__ import annotations

import contextlib
import socket


def _set(sock) -> None:
    with contextlib.suppress(OSError, AttributeError):  # not TCP (a test double)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)


def no_nagle(client) -> None:
    """Install on ``client`` (chaining any ``on_socket_open`` already there)."""
    prev = client.on_socket_open

    def on_socket_open(c, userdata, sock) -> None:
        _set(sock)
        if prev is not None:
            prev(c, userdata, sock)

    client.on_socket_open = on_socket_open
    if client.socket() is not None:
        _set(client.socket())
