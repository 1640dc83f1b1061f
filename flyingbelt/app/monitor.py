"""The monitor: the commanded angle and the board's target over the last minute, the current
visitor, the camera's frame rate and the link's health."""

from __future__ import annotations

import io
import math
import threading
import time
from collections import deque


class Monitor:
    def __init__(self, window_s: float = 60.0) -> None:
        self.window_s = window_s
        self.commanded: deque[tuple[float, float]] = deque()  # (wall s, deg) sent by tracking
        self.board: deque[tuple[float, float, float]] = deque()  # (wall s, pos deg, target deg)
        self.frame_times: deque[float] = deque(maxlen=30)
        self.visitor: int | None = None
        self.visitors = 0
        self.lock = threading.Lock()
        self.t0 = time.monotonic()

    def _trim(self, q: deque, now: float) -> None:
        while q and q[0][0] < now - self.window_s:
            q.popleft()

    def frame(self, record, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        with self.lock:
            self.frame_times.append(now)
            self.visitor, self.visitors = record.chosen, len(record.visitors)

    def sent(self, angle_deg: float, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        with self.lock:
            self.commanded.append((now, angle_deg))
            self._trim(self.commanded, now)

    def board_status(self, pos_deg: float, target_deg: float, now: float | None = None) -> None:
        now = time.monotonic() if now is None else now
        with self.lock:
            self.board.append((now, pos_deg, target_deg))
            self._trim(self.board, now)

    def fps(self) -> float:
        with self.lock:
            ts = list(self.frame_times)
        if len(ts) < 2 or time.monotonic() - ts[-1] > 2.0:
            return 0.0
        return (len(ts) - 1) / (ts[-1] - ts[0])

    def words(self) -> str:
        who = "nobody" if self.visitor is None else f"visitor {self.visitor}"
        return f"following {who} ({self.visitors} in the region); camera {self.fps():.1f} " \
               "frames/s"

    def figure_png(self) -> bytes:
        now = time.monotonic()
        with self.lock:
            cmd, board = list(self.commanded), list(self.board)
        from matplotlib.figure import Figure  # on first use: a faster first page

        fig = Figure(figsize=(9, 3), dpi=80)
        ax = fig.subplots()
        if board:
            t = [b[0] - now for b in board]
            ax.plot(t, [wrap_deg(b[1]) for b in board], ".", ms=2, label="belt (board)")
            ax.plot(t, [wrap_deg(b[2]) for b in board], ".", ms=2, label="board's target")
        if cmd:
            ax.plot([c[0] - now for c in cmd], [wrap_deg(c[1]) for c in cmd], "x", ms=4,
                    label="commanded by tracking")
        ax.set(xlim=(-self.window_s, 0), ylim=(-185, 185), yticks=range(-180, 181, 90),
               xlabel="t [s] (0 = now)", ylabel="angle [deg] (−180…180)")
        if board or cmd:
            ax.legend(fontsize=8, loc="upper left")
        fig.subplots_adjust(left=0.1, right=0.98, bottom=0.17, top=0.95)
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        return buf.getvalue()


def wrap_deg(a: float) -> float:
    """An angle in degrees wrapped to (−180, 180]."""
    return math.degrees(math.atan2(math.sin(math.radians(a)), math.cos(math.radians(a))))
