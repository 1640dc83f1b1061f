"""The sensitivity function V(ω, ξ) of an FIR shaper and its zero-vibration conditions (§V).

For taps h_i at t_i = i·Ts and a mode (ω, ξ), with σ = ξω + iω_d and ω_d = ω√(1 − ξ²),

    C + iS = F(σ) = Σ h_i e^{σ t_i},     V = e^{−ξω t_n} |F(σ)|.

V has a kink at zero, so the conditions are written on C and S: V = 0 ⇔ C = S = 0, and the
robustness conditions ∂V/∂ω = ∂V/∂ξ = 0 (at V = 0) ⇔ ∂C/∂ω = ∂S/∂ω = ∂C/∂ξ = ∂S/∂ξ = 0.
Both derivatives are F'(σ)·∂σ/∂(ω, ξ), so the four rows have rank two: rank-revealing QR drops
the dependent ones. Order 2 (ZVDD) adds the second derivatives in ω and ξ.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla

from flyingbelt.modes import ModalSet, Mode


def _sigma(mode_omega: float, xi: float) -> complex:
    return complex(xi * mode_omega, mode_omega * np.sqrt(1.0 - xi * xi))


def mode_rows(mode: Mode, t_s: np.ndarray) -> np.ndarray:
    """Real rows (each · h = 0) of C, S and their ω/ξ derivatives up to ``mode.order``.

    Derivatives of e^{σ(ω,ξ) t} by the chain rule: ∂/∂ω → σ_ω t e^{σt},
    ∂²/∂ω² → (σ_ωω t + σ_ω² t²) e^{σt}, etc., with σ_ω, σ_ξ, σ_ωω, σ_ωξ, σ_ξξ in closed form.
    """
    w, z = mode.omega, mode.xi
    r = np.sqrt(1.0 - z * z)
    s_w, s_z = complex(z, r), complex(w, -w * z / r)
    s_ww, s_wz, s_zz = 0j, complex(1.0, -z / r), complex(0.0, -w / r**3)
    e = np.exp(_sigma(w, z) * t_s)
    cols = [e]
    if mode.order >= 1:
        cols += [s_w * t_s * e, s_z * t_s * e]
    if mode.order >= 2:
        cols += [(s_ww * t_s + s_w**2 * t_s**2) * e, (s_wz * t_s + s_w * s_z * t_s**2) * e,
                 (s_zz * t_s + s_z**2 * t_s**2) * e]
    rows = []
    for c in cols:
        rows += [c.real, c.imag]
    return np.array(rows)


def condition_rows(modes: ModalSet, n: int, ts_s: float) -> np.ndarray:
    """Every mode's ``mode_rows`` over n taps, unscaled: the first k columns of the rows for
    n taps are the rows for k taps (``equality_from_rows`` takes a prefix)."""
    t = np.arange(n) * ts_s
    return np.concatenate([mode_rows(m, t) for m in modes])


def equality_system(modes: ModalSet, n: int, ts_s: float, rank_tol: float = 1e-10
                    ) -> tuple[np.ndarray, np.ndarray]:
    """A_eq h = b_eq for an n-tap shaper: every mode's rows (independent ones only, each scaled
    to unit norm) and unity DC gain Σh = 1 as the last row."""
    return equality_from_rows(condition_rows(modes, n, ts_s), rank_tol)


def equality_from_rows(rows: np.ndarray, rank_tol: float = 1e-10
                       ) -> tuple[np.ndarray, np.ndarray]:
    """``equality_system`` from the condition rows over n = rows.shape[1] taps."""
    n = rows.shape[1]
    norms = np.sqrt(np.add.reduce(rows * rows, axis=1))  # np.linalg.norm's own formula
    nonzero = norms > 0
    rows = (rows if nonzero.all() else rows[nonzero]) / norms[nonzero, None]
    # rank-revealing QR on the rows: keep a maximal independent subset
    d, piv = _pivoted_qr_diagonal(rows.T)
    keep = np.sort(piv[: int(np.sum(d > rank_tol * d[0]))])
    A = np.empty((keep.size + 1, n))
    A[:-1] = rows[keep]
    A[-1] = 1.0 / np.sqrt(n)
    b = np.zeros(A.shape[0])
    b[-1] = 1.0 / np.sqrt(n)
    return A, b


def _pivoted_qr_diagonal(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """|diag R| and the column pivots of a = Q R P (LAPACK's dgeqp3, as
    ``scipy.linalg.qr(a, mode="r", pivoting=True)`` computes them — called directly: the
    wrapper's workspace query and checks cost more than the QR of a thin matrix)."""
    k = a.shape[1]
    qr, jpvt, _, _, info = sla.lapack.dgeqp3(a, lwork=2 * k + (k + 1) * 64)
    if info != 0:
        raise np.linalg.LinAlgError(f"dgeqp3 failed (info = {info})")
    return np.abs(np.diagonal(qr)), jpvt - 1


def sensitivity(taps: np.ndarray, ts_s: float, omega, xi) -> np.ndarray:
    """V(ω, ξ): the residual vibration relative to an unshaped step (1 = none removed)."""
    taps = np.asarray(taps, float)
    t = np.arange(len(taps)) * ts_s
    omega = np.atleast_1d(np.asarray(omega, float))
    xi = np.broadcast_to(np.asarray(xi, float), omega.shape)
    out = np.empty(omega.shape)
    for k, (w, z) in enumerate(zip(omega.ravel(), xi.ravel(), strict=True)):
        s = _sigma(w, z)
        # e^{−ξω t_n} |Σ h e^{σ t}| computed as |Σ h e^{σ (t − t_n)}| (no overflow)
        out.flat[k] = abs(np.sum(taps * np.exp(s * (t - t[-1]))))
    return out


def sensitivity_impulses(amplitudes, times_s, omega, xi=0.0) -> np.ndarray:
    """V(ω, ξ) of a continuous shaper: impulses ``amplitudes`` at ``times_s`` [s], relative to
    an unshaped step of the same size (so the amplitudes need not sum to 1)."""
    a, t = np.asarray(amplitudes, float), np.asarray(times_s, float)
    total = a.sum()
    if not total > 0:
        raise ValueError(f"the amplitudes must have a positive sum, got {total!r}")
    a = a / total
    omega = np.atleast_1d(np.asarray(omega, float))
    xi = np.broadcast_to(np.asarray(xi, float), omega.shape)
    sig = xi * omega + 1j * omega * np.sqrt(1 - xi**2)
    return np.abs(np.exp(np.multiply.outer(sig, t - t[-1])) @ a)


def residuals(taps: np.ndarray, ts_s: float, modes: ModalSet) -> dict[str, np.ndarray]:
    """Per mode, |C|, |S| and the derivative rows of ``mode_rows`` applied to the taps."""
    t = np.arange(len(taps)) * ts_s
    return {m.name or f"{m.omega:.4g}": np.abs(mode_rows(m, t) @ taps) for m in modes}
