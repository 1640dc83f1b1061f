"""α − ε2 during a large turn: the swing taken about the rest point the turn drags along.

``moves.deflection`` treats every mode as following the rotor angle α, which holds for small
moves. The swing does not follow α: the belt's centre of mass rests at ρ·e^{iα} under a rotor
at α (``shaping.turns``), so a turn drags its rest point along an arc. As an isotropic pendulum
about that moving point, its complex offset w from the rest point follows p = e^{iα} − 1
through the same response Y(s) = (s² + 2ξωs)/(s² + 2ξωs + ω²) as a linear mode follows α, and
only the part of w across the buckle's radius turns the buckle:

    α − ε2 = Σ_torsion c_m·(Y_m * α) + Σ_swing c_m·Im(e^{−iα}·(Y_m * p)).

For small α, p ≈ iα and the swing term is c_m·(Y_m * α): ``moves.deflection`` again, with the
same participations c_m (the swing's fitted one is ρ/r_b, the CoM's offset over the buckle's
radius). On the paper's belt a 180° move through the gentle class shows the difference: the
linear map misses the nonlinear model by up to 1.7°, this one by 0.13°.

On the taps h of a move D (a_k = Σ_{j<k} h_j, e_k = e^{iDa_k}; the stage moves linearly
between ticks), Y * p at tick k is Σ_m Q_km e_m with Q_km = S_k,m−1 − S_km (S: the response to
a one-tick ramp, ``deflection.ramp_response``). Its Jacobian in h is exact and dense: what the
gentle class's sequential QP linearises. The follower reaches each tick's reference one tick
later, which delays the whole response by 10 ms and changes neither its energy nor its peak.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import toeplitz

from flyingbelt.modes import ModalSet
from flyingbelt.moves.deflection import mode_weights, ramp_response
from flyingbelt.moves.swing import across_value, swing_integrals


class TurnDeflection:
    """α − ε2 at every tick of ``window_s`` for a move through ``n_taps`` taps of ``modes``
    (``weights``: the participations c_m, default every mode alike; modes whose name starts
    with ``swing`` swing about the moving rest point)."""

    def __init__(self, modes: ModalSet, ts_s: float, n_taps: int, window_s: float,
                 weights=None, swing: str = "swing") -> None:
        n = round(window_s / ts_s)
        if n < n_taps or n_taps < 1:
            raise ValueError(f"the window ({window_s} s) is shorter than the shaper "
                             f"({n_taps} taps)")
        c = mode_weights(modes, weights)
        self.n_taps, self.n = n_taps, n
        self.c_swing = float(sum(ci for ci, md in zip(c, modes, strict=True)
                                 if md.name.startswith(swing)))  # the swing modes' share
        self.torsion = np.zeros((n, n_taps))
        self.swing = np.zeros((n, n_taps + 1))
        for ci, mode in zip(c, modes, strict=True):
            s = ci * toeplitz(ramp_response(mode, ts_s, n), np.zeros(n_taps))
            if mode.name.startswith(swing):
                self.swing[:, 1:] += s  # Q_km = S_k,m−1 − S_km
                self.swing[:, :-1] -= s
            else:
                self.torsion += s
        self.at = np.minimum(np.arange(n), n_taps)  # the index of α at each tick

    def _parts(self, taps: np.ndarray, move_rad: float):
        taps = np.asarray(taps, dtype=float)
        if taps.shape != (self.n_taps,):
            raise ValueError(f"need {self.n_taps} taps, got shape {taps.shape}")
        e = np.exp(1j * move_rad * np.concatenate([[0.0], np.cumsum(taps)]))
        z = self.swing @ e
        y = move_rad * (self.torsion @ taps) + np.imag(np.conj(e[self.at]) * z)
        return y, e, z

    def __call__(self, taps: np.ndarray, move_rad: float) -> np.ndarray:
        """α − ε2 [rad] at every tick of the window for a move of ``move_rad`` through taps."""
        return self._parts(taps, move_rad)[0]

    def jacobian(self, taps: np.ndarray, move_rad: float) -> tuple[np.ndarray, np.ndarray]:
        """(α − ε2, its derivative in the taps: window × n_taps)."""
        y, e, z = self._parts(taps, move_rad)
        back = np.conj(e[self.at])
        d_alpha = np.imag(back[:, None] * self.swing * (1j * move_rad * e)[None, :])
        d_alpha[np.arange(self.n), self.at] += np.imag(-1j * move_rad * back * z)
        tail = np.cumsum(d_alpha[:, ::-1], axis=1)[:, ::-1]  # ∂/∂h_j = Σ_{m>j} ∂/∂a_m
        return y, move_rad * self.torsion + tail[:, 1:]


def swing_residual_pkpk(taps: np.ndarray, ts_s: float, move_rad: float, omega_rad_s: float,
                        c_swing: float) -> float:
    """The α − ε2 [rad, pk-pk] an undamped swing mode (participation ``c_swing``) leaves after a
    move of D = ``move_rad`` through ``taps``, in closed form: c·|I₊ − e^{2iD}·Ī₋|
    (``moves.swing``). After the move the offset w is two circular swings, I₊/2·e^{iωt} and
    I₋/2·e^{−iωt} (per unit of the CoM's offset); seen across the buckle's radius at α = D,
    Im(e^{−iD}w), they add to one sinusoid of amplitude |I₊ − e^{2iD}Ī₋|/2. So the swing's
    amplitude R = (|I₊| + |I₋|)/2 bounds what reaches α − ε2, and the phase between I₊ and I₋
    decides how much does."""
    i_plus, i_minus = swing_integrals(taps, ts_s, move_rad, omega_rad_s)
    return float(c_swing * abs(across_value(i_plus, i_minus, move_rad)))


def swing_size_pkpk(taps: np.ndarray, ts_s: float, move_rad: float, omega_rad_s: float,
                    c_swing: float) -> float:
    """The most α − ε2 [rad, pk-pk] the swing a move of ``move_rad`` leaves can show at any
    later orientation of the buckle: c·(|I₊| + |I₋|) = 2c·R. The two circular swings keep
    turning at ±ω in the room whatever the rotor does afterwards, so seen across the radius at
    a later angle α' they add to |I₊ − e^{2iα'}·Ī₋|/2, largest at e^{2iα'} = −I₊/Ī₋: a move that
    leaves little across its own end angle (``swing_residual_pkpk``) can leave more along it,
    and the next turn shows it."""
    i_plus, i_minus = swing_integrals(taps, ts_s, move_rad, omega_rad_s)
    return float(c_swing * (abs(i_plus) + abs(i_minus)))
