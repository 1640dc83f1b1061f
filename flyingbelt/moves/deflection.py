"""How far the belt lags its rotor during a move, α − ε2, as a linear map of a class's taps.

Each mode (ω, ξ) is a coordinate z that follows the rotor, z'' + 2ξωz' + ω²z = ω²α; its
deflection y = α − z obeys

    Y(s)/A(s) = (s² + 2ξωs) / (s² + 2ξωs + ω²),

and the belt's α − ε2 is Σ_m c_m y_m, with the participations c_m (Σ c_m = 1: a step of α is
all deflection at first) fitted to the linear model's own response (``participations``). The
stage moves linearly between ticks (the follower), so a move of D through taps h deflects the
belt by y = D·S h, S the Toeplitz matrix of the response to a one-tick ramp to 1
(``deflection_matrix``). Its energy ‖S h‖² and peak are what ``moves.gentle`` minimises: the
quasi-static lag of a fast turn (≈ α̈/ω²), which the shaper's zeros do not remove, and which the
twin counts as vibration while the belt tracks.
"""

from __future__ import annotations

import control
import numpy as np
from scipy.linalg import toeplitz

from flyingbelt.modes import ModalSet, Mode

#: The largest misfit of ``participations`` [fraction of the response's peak] before the modal
#: set is said not to describe the belt's α − ε2.
FIT_TOL = 0.01


def ramp_response(mode: Mode, ts_s: float, n_samples: int) -> np.ndarray:
    """One mode's deflection y at t_k = k·Ts for α rising linearly from 0 to 1 over one tick."""
    if n_samples < 2 or not ts_s > 0:
        raise ValueError(f"need Ts > 0 and ≥ 2 samples, got Ts = {ts_s}, {n_samples}")
    w, z = mode.omega, mode.xi
    sys = control.tf([1.0, 2 * z * w, 0.0], [1.0, 2 * z * w, w * w])
    t = np.arange(n_samples) * ts_s
    return np.asarray(control.forced_response(sys, T=t, U=np.minimum(t / ts_s, 1.0)).outputs)


def participations(lin, modes: ModalSet, ts_s: float = 0.01, window_s: float = 12.0
                   ) -> tuple[float, ...]:
    """c_m of each of ``modes`` in the linear model ``lin``'s α − ε2: fitted (least squares)
    on the model's own modes to its response to the one-tick ramp, each then given to the
    nearest of ``modes`` in frequency (a design set may round them). Raises ``ValueError`` if
    the model's modes do not reproduce its response."""
    n = round(window_s / ts_s)
    t = np.arange(n) * ts_s
    target = lin.step(t, np.minimum(t / ts_s, 1.0))["torsion_error"]
    own = lin.modal_set()
    basis = np.column_stack([ramp_response(m, ts_s, n) for m in own])
    c, *_ = np.linalg.lstsq(basis, target, rcond=None)
    misfit = float(np.max(np.abs(basis @ c - target)) / np.max(np.abs(target)))
    if misfit > FIT_TOL:
        raise ValueError(f"the belt's modes reproduce its α − ε2 only to {100 * misfit:.2g} % "
                         "of its peak")
    out = np.zeros(len(modes))
    for m, ci in zip(own, c, strict=True):
        out[int(np.argmin([abs(d.omega - m.omega) for d in modes]))] += ci
    return tuple(float(v) for v in out)


def mode_weights(modes: ModalSet, weights=None) -> np.ndarray:
    """The participations c_m as an array, one per mode (default: every mode alike, 1/K each);
    ``ValueError`` unless there is one finite weight per mode."""
    c = np.full(len(modes), 1.0 / len(modes)) if weights is None else np.asarray(weights, float)
    if c.shape != (len(modes),) or not np.all(np.isfinite(c)):
        raise ValueError(f"need one finite weight per mode ({len(modes)}), got {weights!r}")
    return c


def deflection_matrix(modes: ModalSet, ts_s: float, n_taps: int, window_s: float,
                      weights=None) -> np.ndarray:
    """S (window × n_taps): α − ε2 at every tick of the window for a unit move through taps h
    is S h. ``weights``: the participations c_m (``mode_weights``)."""
    n = round(window_s / ts_s)
    if n < n_taps:
        raise ValueError(f"the window ({window_s} s) is shorter than the shaper ({n_taps} taps)")
    c = mode_weights(modes, weights)
    s = sum(ci * ramp_response(m, ts_s, n) for ci, m in zip(c, modes, strict=True))
    return toeplitz(s, np.zeros(n_taps))
