"""A background loop that calls a function at a steady rate until stopped (the camera and the
live status). Nothing starts until ``start()``: importing or building the app runs no loop."""

from __future__ import annotations

import logging
import threading
import time

log = logging.getLogger(__name__)


class Loop:
    def __init__(self, name: str, rate_hz: float, step, on_error=None) -> None:
        self.name, self.period, self.step, self.on_error = name, 1.0 / rate_hz, step, on_error
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> None:
        if self.running:
            return
        self._stop.clear()
        self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)
        self._thread.start()

    def stop(self, wait_s: float = 2.0) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(wait_s)
        self._thread = None

    def _run(self) -> None:
        t_next = time.monotonic()
        while not self._stop.is_set():
            try:
                self.step()
            except Exception as e:  # a loop must not die silently: tell the page, keep going
                log.exception("%s loop", self.name)
                if self.on_error is not None:
                    self.on_error(e)
            t_next += self.period
            delay = t_next - time.monotonic()
            if delay < 0:
                t_next, delay = time.monotonic(), 0.0
            self._stop.wait(delay)


class Coalescing:
    """Runs ``fn`` in a background thread on ``request()``; requests that arrive while it runs
    make one more run afterwards (the latest settings win). The kernel stays free to take the
    installer's typing and clicks while a design is computed."""

    def __init__(self, name: str, fn) -> None:
        self.name, self.fn = name, fn
        self._lock = threading.Lock()
        self._pending = False
        self._thread: threading.Thread | None = None

    def request(self) -> None:
        with self._lock:
            self._pending = True
            if self._thread is not None and self._thread.is_alive():
                return
            self._thread = threading.Thread(target=self._run, name=self.name, daemon=True)
            self._thread.start()

    def wait(self, timeout_s: float = 60.0) -> None:
        t = self._thread
        if t is not None:
            t.join(timeout_s)

    def _run(self) -> None:
        while True:
            with self._lock:
                if not self._pending:
                    return
                self._pending = False
            try:
                self.fn()
            except Exception:  # fn reports its own problems; never let the thread die loudly
                log.exception("%s", self.name)
