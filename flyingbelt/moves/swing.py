"""The turn's swing integrals I± of a shaped move, and their gradients in the taps.

For taps h (cumulative a_m = Σ_{j<m} h_j, a_0 = 0) and a move D, the staircase reference
α_m = D·a_m leaves the swing (per metre of the CoM offset, ``shaping.turns``)

    I± = Σ_k (e^{iDa_{k+1}} − e^{iDa_k}) e^{∓iωt_k},    R = (|I₊| + |I₋|)/2.

Summing by parts, Σ_k c_k (e_{k+1} − e_k) = Σ_m e_m (c_{m−1} − c_m) with c_{−1} = c_n = 0, and
∂e_m/∂h_j = iD e_m [j < m], so ∂I/∂h_j = iD Σ_{m>j} e_m (c_{m−1} − c_m): one reversed
cumulative sum per integral. These rows are what the move-class designs linearise:
``octagon_cuts`` bounds each linearised |I| by a regular octagon's support lines, and
``across_cuts`` the combination A = I₊ − e^{2iD}·Ī₋ that reaches the buckle's angle, and
``amplitude_cuts`` the swing's size |I₊| + |I₋| = 2R, what reaches it in the worst orientation.
"""

from __future__ import annotations

import numpy as np

DIRECTIONS = np.exp(1j * np.pi * np.arange(8) / 4)  # |z| ≤ t/cos(π/8) ⇐ Re(z·ū) ≤ t for all u


def swing_integrals(taps: np.ndarray, ts_s: float, move_rad: float, omega_rad_s: float
                    ) -> tuple[complex, complex]:
    """(I₊, I₋) of a move of ``move_rad`` through ``taps``."""
    a = np.concatenate([[0.0], np.cumsum(taps)])
    d = np.diff(np.exp(1j * move_rad * a))
    t = np.arange(len(taps)) * ts_s
    return complex(np.sum(d * np.exp(-1j * omega_rad_s * t))), \
        complex(np.sum(d * np.exp(1j * omega_rad_s * t)))


def swing_gradients(taps: np.ndarray, ts_s: float, move_rad: float, omega_rad_s: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """(∂I₊/∂h, ∂I₋/∂h): complex rows, one entry per tap."""
    a = np.concatenate([[0.0], np.cumsum(taps)])
    e = np.exp(1j * move_rad * a)
    t = np.arange(len(taps)) * ts_s
    out = []
    for sign in (-1.0, 1.0):
        c = np.concatenate([[0.0], np.exp(sign * 1j * omega_rad_s * t), [0.0]])
        g = e * (c[:-1] - c[1:])
        tail = np.cumsum(g[::-1])[::-1]  # Σ_{m' ≥ m}
        out.append(1j * move_rad * tail[1:])
    return out[0], out[1]


def swing_residual(taps: np.ndarray, ts_s: float, move_rad: float, omega_rad_s: float
                   ) -> float:
    """R = (|I₊| + |I₋|)/2 (equal to ``shaping.turns.turn_residual``)."""
    i_plus, i_minus = swing_integrals(taps, ts_s, move_rad, omega_rad_s)
    return (abs(i_plus) + abs(i_minus)) / 2


def across_value(i_plus, i_minus, move_rad: float):
    """A = I₊ − e^{2iD}·Ī₋ from the integrals (or their gradients): twice the swing left across
    the buckle's radius after a move of D (per unit of the CoM's offset;
    ``moves.turn_deflection.swing_residual_pkpk``)."""
    turn = np.exp(2j * move_rad)
    return i_plus - turn * np.conj(i_minus)


def _octagon(x: np.ndarray, basis: np.ndarray, value: complex, gradient: np.ndarray):
    """One linearised complex value's eight support-line rows and offsets (see below)."""
    gb = gradient @ basis
    rows = [np.real(gb * np.conj(u)) for u in DIRECTIONS]
    return rows, [r @ x - np.real(value * np.conj(u)) for r, u in zip(rows, DIRECTIONS,
                                                                       strict=True)]


def _linearised_cuts(x: np.ndarray, basis: np.ndarray, ts_s: float, pairs, parts
                     ) -> tuple[np.ndarray, np.ndarray]:
    """The octagon rows and offsets of every complex value ``parts`` makes of each (move, ω):
    ``parts((I₊, I₋), (∇I₊, ∇I₋), move)`` gives (value, gradient) pairs."""
    h = basis @ x
    rows, offsets = [], []
    for move_rad, omega in pairs:
        values = swing_integrals(h, ts_s, move_rad, omega)
        gradients = swing_gradients(h, ts_s, move_rad, omega)
        for v, g in parts(values, gradients, move_rad):
            r, c = _octagon(x, basis, v, g)
            rows += r
            offsets += c
    return np.array(rows), np.array(offsets)


def octagon_cuts(x: np.ndarray, basis: np.ndarray, ts_s: float, pairs
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The swing integrals linearised at knots x (taps h = basis·x) for every (move [rad],
    ω [rad/s]) of ``pairs``, each of I₊, I₋ and each octagon side u: rows r and offsets c with
    Re(ū·I(x')) ≈ r·x' − c. So r·x' ≤ b + c for all u bounds |I(x')| by b/cos(π/8)."""
    return _linearised_cuts(x, basis, ts_s, pairs,
                            lambda values, gradients, _: zip(values, gradients, strict=True))


def across_cuts(x: np.ndarray, basis: np.ndarray, ts_s: float, pairs
                ) -> tuple[np.ndarray, np.ndarray]:
    """As ``octagon_cuts``, for A = I₊ − e^{2iD}·Ī₋ (``across_value``) of every (move, ω)."""
    return _linearised_cuts(
        x, basis, ts_s, pairs,
        lambda values, gradients, d: [(across_value(*values, d), across_value(*gradients, d))])


def amplitude_cuts(x: np.ndarray, basis: np.ndarray, ts_s: float, pairs
                   ) -> tuple[np.ndarray, np.ndarray]:
    """As ``octagon_cuts``, for |I₊| + |I₋| of every (move, ω): rows r and offsets c with
    Re(ū·I₊(x')) + Re(v̄·I₋(x')) ≈ r·x' − c for each of the 64 pairs of octagon sides (u, v). So
    r·x' ≤ b + c for all of them bounds |I₊| + |I₋| by b/cos(π/8)."""
    rows, offsets = octagon_cuts(x, basis, ts_s, pairs)
    k = len(DIRECTIONS)
    rows = rows.reshape(len(pairs), 2, k, -1)
    offsets = offsets.reshape(len(pairs), 2, k)
    summed = rows[:, 0, :, None, :] + rows[:, 1, None, :, :]  # (pair, u, v, knot)
    return (summed.reshape(len(pairs) * k * k, -1),
            (offsets[:, 0, :, None] + offsets[:, 1, None, :]).ravel())
