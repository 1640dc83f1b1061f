"""Static equilibrium, linearization about it, modes and the FRF (paper §IV-B).

The linear model is built on the constraint manifold. With δq = N z + P δα (N spans the null
space of C_q, P = −C_q⁺ c_α keeps the cables at their length when α moves),

    M_r z̈ + D_r ż + K_r z = −A α̈ + B_d α̇ − F α,

M_r = NᵀMN, K_r = NᵀKN (K = ∂(C_qᵀλ − f^E)/∂q, gravity plus the cables' geometric stiffness),
A = NᵀMP, F = Nᵀ(KP + ∂(C_qᵀλ)/∂α), D_r, B_d from the damping. The α̈ and α̇ terms are removed
by the substitutions w = z + M_r⁻¹A α and v = ẇ − b₁ α, which leaves a proper state space
from α to [ε2, ϑ2, α − ε2]. Its DC gain from α to ε2 is 1: the suspension is symmetric about Z,
so turning the rotor and waiting turns the belt rigidly.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg as sla
from scipy.spatial.transform import Rotation

from flyingbelt.model.numeric import Damping, Model
from flyingbelt.modes import ModalSet, Mode
from flyingbelt.params import BeltParams

OUTPUTS = ("epsilon2", "theta2", "torsion_error")


@dataclass(frozen=True)
class Equilibrium:
    """The belt at rest under the rotor at α = 0: q = [X, Y, Z, yaw, pitch, roll] (ZYX, O2),
    multipliers λ and cable tensions [N]; ``theta2`` is the paper's nutation at rest [rad]."""

    q: np.ndarray
    lam: np.ndarray
    tensions_N: np.ndarray
    epsilon2: float
    theta2: float

    def rotated(self, alpha: float) -> np.ndarray:
        """The equilibrium configuration under the rotor at angle ``alpha`` [rad]."""
        c, s = np.cos(alpha), np.sin(alpha)
        q = self.q.copy()
        q[0], q[1] = c * self.q[0] - s * self.q[1], s * self.q[0] + c * self.q[1]
        q[3] += alpha
        return q


def equilibrium(params: BeltParams, tol: float = 1e-14, max_iter: int = 50) -> Equilibrium:
    """Newton's method on C_qᵀλ = f^E, c(q) = 0, from the belt hanging level below the rotor."""
    model = Model(params)
    q = np.array([0.0, 0.0, -params.drop_m, params.kappa_rad, 0.0, 0.0])
    lam = np.full(3, params.m2_kg * params.g_m_s2 / (3 * params.drop_m))
    a = np.zeros(3)
    for _ in range(max_iter):
        res, K, _ = model.statics(q, lam)
        c, Cq, _ = model.constraint_pieces(q, a)
        F = np.concatenate([res, c])
        if np.max(np.abs(F)) < tol * max(1.0, params.m2_kg * params.g_m_s2):
            break
        J = np.block([[K, Cq.T], [Cq, np.zeros((3, 3))]])
        step = np.linalg.solve(J, -F)
        q, lam = q + step[:6], lam + step[6:]
    else:
        raise RuntimeError(f"equilibrium did not converge for belt {params.name!r}")
    obs = model.observe(np.concatenate([q, np.zeros(6)]), a)
    eps = float(np.arctan2(obs[1], obs[0]))
    theta = float(np.arctan2(np.hypot(obs[2], obs[3]), obs[4]))
    if np.any(lam <= 0):
        raise ValueError(f"belt {params.name!r} has a slack cable at rest (λ = {lam})")
    return Equilibrium(q, lam, lam * np.array(params.cable_lengths_m), eps, theta)


def turn_geometry(params: BeltParams, eq: Equilibrium | None = None) -> tuple[float, float]:
    """(ρ, r_P) [m]: the horizontal distances of the belt's CoM and of its buckle P2 from the
    rotor axis at rest. A turn drags the CoM's rest point along an arc of radius ρ (see
    ``flyingbelt.shaping.turns``); a sideways swing u moves ε2 by about u / r_P."""
    eq = eq if eq is not None else equilibrium(params)
    rot = Rotation.from_euler("ZYX", eq.q[3:6])  # yaw about Z, pitch about y', roll about x''
    com = eq.q[:3] + rot.apply([params.c2_m, 0.0, 0.0])
    buckle = eq.q[:3] + rot.apply([params.r2_m, 0.0, 0.0])
    return float(np.hypot(com[0], com[1])), float(np.hypot(buckle[0], buckle[1]))


@dataclass(frozen=True)
class LinearModel:
    """The linearized belt: ``sys`` (python-control StateSpace, input α [rad], outputs
    ``OUTPUTS`` [rad]), the reduced matrices, the equilibrium and the named modes."""

    sys: control.StateSpace
    eq: Equilibrium
    M_r: np.ndarray
    K_r: np.ndarray
    D_r: np.ndarray
    N: np.ndarray
    modes: tuple[Mode, ...]
    shapes: np.ndarray  # mode shapes in q (6 × n_modes), columns in the order of ``modes``

    def modal_set(self, merge_rtol: float = 1e-2) -> ModalSet:
        """The distinct modes for shaper design: modes closer than ``merge_rtol`` (the two
        nearly equal swings) merge into one at their mean frequency, named by the first."""
        groups: list[list[Mode]] = []
        for m in self.modes:
            if groups and m.omega - groups[-1][0].omega <= merge_rtol * m.omega:
                groups[-1].append(m)
            else:
                groups.append([m])
        merged = [Mode(float(np.mean([m.omega for m in g])), float(np.mean([m.xi for m in g])),
                       g[0].name.split(" ")[0]) for g in groups]
        return ModalSet(tuple(merged))

    def frf(self, omega_rad_s: np.ndarray, output: str = "epsilon2") -> np.ndarray:
        """Complex frequency response from α to ``output`` at ``omega_rad_s``."""
        k = OUTPUTS.index(output)
        resp = self.sys[k, 0](1j * np.asarray(omega_rad_s))
        return np.asarray(resp).ravel()

    def step(self, t_s: np.ndarray, alpha_rad: np.ndarray) -> dict[str, np.ndarray]:
        """Response to a sampled α(t) (linear interpolation): the outputs as deviations."""
        res = control.forced_response(self.sys, T=t_s, U=alpha_rad)
        return {name: res.outputs[i] for i, name in enumerate(OUTPUTS)}


def _reduced(model: Model, eq: Equilibrium):
    """Reduced mass, damping, stiffness and input matrices on the constraint manifold."""
    q = eq.q
    _, K, H_alpha = model.statics(q, eq.lam)
    _, Cq, c_alpha = model.constraint_pieces(q, np.zeros(3))
    M = model.mass(q)
    D, E = model.damping_matrices(q)
    N = sla.null_space(Cq)
    P = -np.linalg.pinv(Cq) @ c_alpha
    M_r, K_r, D_r = N.T @ M @ N, N.T @ K @ N, N.T @ D @ N
    A = N.T @ M @ P
    F = N.T @ (K @ P + H_alpha)
    B_d = N.T @ (E - D @ P)
    K_r = (K_r + K_r.T) / 2
    M_r = (M_r + M_r.T) / 2
    return N, P, M_r, K_r, D_r, A, F, B_d


def _output_rows(model: Model, eq: Equilibrium) -> np.ndarray:
    """∂[ε2, ϑ2]/∂q at the equilibrium (2 × 6), by the chain rule through the buckle and z2."""
    x = np.concatenate([eq.q, np.zeros(6)])
    xP, yP, r13, r23, r33 = model.observe(x, np.zeros(3))[:5]
    J = model.look_jacobian(eq.q)
    d_eps = (xP * J[1] - yP * J[0]) / (xP**2 + yP**2)
    s = np.hypot(r13, r23)
    if s < 1e-12:
        # level belt (no CoM offset): ϑ2 is not differentiable; its linear gain is zero
        d_theta = np.zeros(6)
    else:
        ds = (r13 * J[2] + r23 * J[3]) / s
        d_theta = (r33 * ds - s * J[4]) / (s**2 + r33**2)
    return np.vstack([d_eps, d_theta])


def linearize(params: BeltParams, damping: Damping | None = None) -> LinearModel:
    """The linear model of ``params`` about its equilibrium (see the module docstring)."""
    model = Model(params, damping or Damping())
    eq = equilibrium(params)
    N, P, M_r, K_r, D_r, A, F, B_d = _reduced(model, eq)
    n = M_r.shape[0]
    Minv = np.linalg.inv(M_r)
    G = Minv @ A
    b1 = Minv @ (B_d + D_r @ G)
    b0 = Minv @ (K_r @ G - F)
    Ass = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K_r, -Minv @ D_r]])
    Bss = np.concatenate([b1, b0 - Minv @ D_r @ b1])[:, None]
    rows = _output_rows(model, eq)
    C = np.zeros((3, 2 * n))
    Dss = np.zeros((3, 1))
    for k, row in enumerate(rows):
        C[k, :n] = row @ N
        Dss[k, 0] = row @ (P - N @ G)
    C[2], Dss[2, 0] = -C[0], 1.0 - Dss[0, 0]  # α − ε2
    sys = control.ss(Ass, Bss, C, Dss, inputs=["alpha"], outputs=list(OUTPUTS))
    modes, shapes = _named_modes(params, eq, M_r, K_r, D_r, N)
    return LinearModel(sys, eq, M_r, K_r, D_r, N, modes, shapes)


def _named_modes(params: BeltParams, eq: Equilibrium, M_r, K_r, D_r, N):
    """Modes from the generalized eigenproblem K_r φ = ω² M_r φ, named by their shapes:
    torsion where the belt's yaw carries most of the kinetic energy, else a swing along or
    across the buckle axis x2."""
    w2, phi = sla.eigh(K_r, M_r)
    if np.any(w2 <= 0):
        raise ValueError(f"belt {params.name!r}: the equilibrium is not stable (ω² = {w2})")
    omega = np.sqrt(w2)
    shapes = N @ phi
    j_o2 = params.J2_kgm2[2] + params.m2_kg * params.c2_m**2
    yaw = eq.q[3]
    modes: list[Mode] = []
    for k in range(len(omega)):
        s = shapes[:, k]
        trans = params.m2_kg * (s[0] ** 2 + s[1] ** 2)
        rot = j_o2 * s[3] ** 2
        if rot > trans:
            name = "torsion"
        else:
            along = abs(np.cos(yaw) * s[0] + np.sin(yaw) * s[1])
            across = abs(-np.sin(yaw) * s[0] + np.cos(yaw) * s[1])
            name = "swing along buckle" if along >= across else "swing across buckle"
        zeta = float(phi[:, k] @ D_r @ phi[:, k] / (2 * omega[k]))  # φᵀM_rφ = 1
        modes.append(Mode(float(omega[k]), min(max(zeta, 0.0), 0.999), name))
    return tuple(modes), shapes


def damp(lin: LinearModel) -> list[tuple[float, float]]:
    """(ω_n [rad/s], ξ) of each oscillatory pole pair, from ``control.damp``."""
    wn, zeta, poles = control.damp(lin.sys, doprint=False)
    out = sorted({(round(float(w), 12), round(float(z), 12))
                  for w, z, p in zip(wn, zeta, poles, strict=True) if p.imag > 0})
    return out
