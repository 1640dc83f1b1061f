"""A class shaper that cancels the turn's swing itself, within what the stage can follow.

Instead of turn nodes (linear zero-vibration conditions below the swing, ~half a node period
each), this design imposes the nonlinear conditions of ``moves.swing`` at the class's design
move D: I₊(D) = I₋(D) = 0 and, for robustness, ∂I₊/∂ω = 0 at the swing mode (I₊ is the part
that samples the spectrum below ω_s). With them, the torsion's linear conditions (``modes``
but the swing) and Σh = 1, and the stage's limits written on the taps — a move of D through
taps h asks for speed h_i·D/Ts and acceleration (h_i − h_{i−1})·D/Ts², so

    0 ≤ h_i ≤ m·v_max·Ts/D,    |h_i − h_{i−1}| ≤ m·a_max·Ts²/D   (ends included),

with a margin m (0.5: the follower's whole-step rounding moves its speed by up to one step per
tick) — the taps minimise ‖h‖² by sequential convex programming: the swing conditions are
linearised at the current taps and each QP (DAQP) asks for a fraction θ of the remaining
residual, halved until it is feasible. A move of D' ≠ D leaves a small residual (R is smooth
in D); the class's shaper is checked over its range by ``classes.worst_residual``.
"""

from __future__ import annotations

import math

import daqp
import numpy as np

from flyingbelt.modes import ModalSet
from flyingbelt.shaping import Shaper
from flyingbelt.shaping.conditions import equality_system
from flyingbelt.shaping.turns import swing_omegas

MARGIN = 0.5


def swing_rows(taps: np.ndarray, ts_s: float, move_rad: float, omega_rad_s: float,
               robust: bool) -> tuple[list[complex], list[np.ndarray]]:
    """The swing conditions' values and complex gradients: I₊, I₋ (and ∂I₊/∂ω)."""
    t = np.arange(taps.size) * ts_s
    a = np.concatenate([[0.0], np.cumsum(taps)])
    e = np.exp(1j * move_rad * a)
    d = np.diff(e)
    weights = [np.exp(-1j * omega_rad_s * t), np.exp(1j * omega_rad_s * t)]
    if robust:
        weights.append(-1j * t * np.exp(-1j * omega_rad_s * t))
    values, grads = [], []
    for c in weights:
        values.append(complex(np.sum(d * c)))
        cc = np.concatenate([[0.0], c, [0.0]])
        tail = np.cumsum((e * (cc[:-1] - cc[1:]))[::-1])[::-1]
        grads.append(1j * move_rad * tail[1:])
    return values, grads


def _qp(a_eq: np.ndarray, b_eq: np.ndarray, h_max: float, dh_max: float,
        previous: np.ndarray | None, prox: float) -> np.ndarray | None:
    """min ½‖h‖² + ½·prox‖h − previous‖² s.t. A h = b, 0 ≤ h ≤ h_max, |Δh| ≤ dh_max."""
    n = a_eq.shape[1]
    diff = np.eye(n + 1, n) - np.eye(n + 1, n, -1)
    c = np.ascontiguousarray(np.vstack([a_eq, diff]))
    m = a_eq.shape[0]
    upper = np.concatenate([np.full(n, h_max), b_eq, np.full(n + 1, dh_max)])
    lower = np.concatenate([np.zeros(n), b_eq, np.full(n + 1, -dh_max)])
    sense = np.concatenate([np.zeros(n), np.full(m, 5), np.zeros(n + 1)]).astype(np.int32)
    f = np.zeros(n) if previous is None else -prox * previous
    x, _, flag, _ = daqp.solve((1.0 + prox) * np.eye(n), f, c, upper, lower, sense,
                               primal_tol=1e-12)
    return np.asarray(x) if flag > 0 else None


def design_direct(modes: ModalSet, ts_s: float, n: int, move_rad: float,
                  max_move_rad: float, v_max: float, a_max: float, margin: float = MARGIN,
                  iters: int = 40, swing: str = "swing") -> tuple[Shaper, float]:
    """The n-tap class shaper for the design move ``move_rad`` and stage limits (rad/s, rad/s²)
    met by every move up to ``max_move_rad``. Returns it and the swing residual R(move_rad)
    it reached (0 when the SCP converged). Raises ``ValueError`` if even the torsion's
    conditions cannot be met within the limits at n taps."""
    if not (0 < move_rad <= max_move_rad <= 2 * math.pi):
        raise ValueError(f"need 0 < move_rad ≤ max_move_rad ≤ 2π, got {move_rad}, "
                         f"{max_move_rad}")
    w_s = min(swing_omegas(modes, swing))
    others = ModalSet(tuple(m for m in modes if not m.name.startswith(swing)))
    a0, b0 = equality_system(others, n, ts_s)
    h_max = margin * v_max * ts_s / max_move_rad
    dh_max = margin * a_max * ts_s**2 / max_move_rad
    h = _qp(a0, b0, h_max, dh_max, None, 0.0)
    if h is None:
        raise ValueError(f"{n} taps cannot meet the torsion's conditions within the stage's "
                         "limits: allow more taps")
    for robust in (False, True):
        for _ in range(iters):
            values, grads = swing_rows(h, ts_s, move_rad, w_s, robust)
            new, theta = None, 1.0
            while new is None and theta > 1e-3:
                rows = [part(g) for g in grads for part in (np.real, np.imag)]
                rhs = [part(g) @ h - theta * part(v) for v, g in zip(values, grads, strict=True)
                       for part in (np.real, np.imag)]
                new = _qp(np.vstack([rows, a0]), np.concatenate([rhs, b0]), h_max, dh_max, h,
                          1.0)
                theta *= 0.5
            if new is None:
                break
            step = float(np.max(np.abs(new - h)))
            h = new
            if step < 1e-10 and theta > 0.9:
                break
    h = np.maximum(h, 0.0)
    h /= h.sum()
    values, _ = swing_rows(h, ts_s, move_rad, w_s, False)
    residual = (abs(values[0]) + abs(values[1])) / 2
    shaper = Shaper(h, ts_s, modes, "direct_class", None, None,
                    meta={"move_rad": move_rad, "max_move_rad": max_move_rad,
                          "limits": (v_max, a_max), "margin": margin})
    return shaper, residual
