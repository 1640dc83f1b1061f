"""``Shaper``: an FIR input shaper on a Ts grid, with its design record."""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from flyingbelt.modes import ModalSet
from flyingbelt.shaping.conditions import sensitivity


@dataclass(frozen=True)
class Shaper:
    """Taps h (Σh = 1, h ≥ 0) at t_i = i·Ts.

    ``kind``: "time_optimal", "h2", a classic name ("zvd", ...) or "file"; ``s_f`` the smoothing
    factor and ``n_min`` the time-optimal length it was designed from (when known).
    """

    taps: np.ndarray
    ts_s: float
    modes: ModalSet | None = None
    kind: str = "h2"
    s_f: float | None = None
    n_min: int | None = None
    meta: dict = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        taps = np.asarray(self.taps, dtype=float)
        if taps.ndim != 1 or taps.size == 0:
            raise ValueError("taps must be a non-empty 1-D array")
        if not np.all(np.isfinite(taps)):
            raise ValueError("taps must be finite (no NaN or inf)")
        taps.setflags(write=False)
        object.__setattr__(self, "taps", taps)

    @property
    def n(self) -> int:
        return int(self.taps.size)

    @property
    def duration_s(self) -> float:
        """Time from the first to the last tap [s] (the delay the shaper adds to a move)."""
        return (self.n - 1) * self.ts_s

    @property
    def h2_norm_sq(self) -> float:
        """‖h‖² = hᵀh = ‖H(z)‖₂² (the quantity the H2 design minimises)."""
        return float(self.taps @ self.taps)

    @property
    def centroid_s(self) -> float:
        """The shaper's group delay at DC, Σ h_i t_i [s]."""
        return float(self.taps @ (np.arange(self.n) * self.ts_s))

    def sensitivity(self, omega_rad_s, xi=0.0) -> np.ndarray:
        """V(ω, ξ): residual vibration relative to an unshaped step."""
        return sensitivity(self.taps, self.ts_s, omega_rad_s, xi)

    def residual_at_modes(self) -> list[float]:
        return [] if self.modes is None else \
            [float(self.sensitivity(m.omega, m.xi)[0]) for m in self.modes]

    def band(self, omega_rad_s: float, xi: float = 0.0, level: float = 0.05,
             span: float = 3.0) -> tuple[float, float]:
        """The contiguous band of ω around ``omega_rad_s`` where V ≤ ``level`` [rad/s]."""
        w = np.linspace(omega_rad_s / span, omega_rad_s * span, 6001)
        v = self.sensitivity(w, xi)
        i0 = int(np.argmin(np.abs(w - omega_rad_s)))
        if v[i0] > level:
            return (float("nan"), float("nan"))
        lo, hi = i0, i0
        while lo > 0 and v[lo - 1] <= level:
            lo -= 1
        while hi < len(w) - 1 and v[hi + 1] <= level:
            hi += 1
        return float(w[lo]), float(w[hi])

    def filter(self, u: np.ndarray, initial: float | None = None) -> np.ndarray:
        """The shaped signal y_k = Σ h_i u_{k−i} (float64); before the signal starts, u is
        ``initial`` (default: its first value, so a shaper at rest does not move)."""
        u = np.asarray(u, dtype=float)
        u0 = u[0] if initial is None else initial
        padded = np.concatenate([np.full(self.n - 1, u0), u])
        return np.convolve(padded, self.taps, mode="valid")

    def stream(self, initial: float = 0.0) -> ShaperStream:
        """A sample-by-sample filter with the firmware's float32 arithmetic."""
        return ShaperStream(self.taps.astype(np.float32), np.float32(initial))


@numba.njit(cache=True)
def _fir_step(taps, ring, head, x):
    """One FIR step in float32, in the firmware's order: the newest sample times h[0] first,
    then back in time; acc += h[i]·x[k−i] with no fused multiply-add."""
    n = taps.size
    head = (head + 1) % n
    ring[head] = x
    acc = np.float32(0.0)
    j = head
    for i in range(n):
        acc = np.float32(acc + np.float32(taps[i] * ring[j]))
        j = j - 1 if j > 0 else n - 1
    return acc, head


class ShaperStream:
    """The streaming form: ``step(x)`` takes one input sample and returns one output (float32)."""

    def __init__(self, taps32: np.ndarray, initial: np.float32) -> None:
        self.taps = np.ascontiguousarray(taps32, dtype=np.float32)
        self.ring = np.full(self.taps.size, initial, dtype=np.float32)
        self.head = 0

    def step(self, x: float) -> float:
        y, self.head = _fir_step(self.taps, self.ring, self.head, np.float32(x))
        return float(y)

    def run(self, xs) -> np.ndarray:
        return np.array([self.step(x) for x in xs], dtype=np.float32)
