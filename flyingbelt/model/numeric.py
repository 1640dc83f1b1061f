"""Numeric access to the generated model: parameters packed once, states in SI units."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from flyingbelt.model import codegen
from flyingbelt.params import BeltParams

#: Baumgarte rate β [1/s] of the cable constraints: c̈ + 2βċ + β²c = 0.
BAUMGARTE_RATE = 20.0


@dataclass(frozen=True)
class Damping:
    """Viscous damping of the belt: CoM drag ``c_v`` [N s/m] (air), and drag ``c_w`` [N m s]
    on the belt's rotation relative to the rotor (filaments)."""

    c_v: float = 0.0
    c_w: float = 0.0

    def __post_init__(self) -> None:
        for name in ("c_v", "c_w"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"damping {name} must be finite and >= 0, got {v}")

    @classmethod
    def modal(cls, params: BeltParams, xi: float) -> Damping:
        """Drag coefficients that give about ``xi`` on the swing (c_v) and torsion (c_w) modes:
        ξ ≈ c_v / (2 m ω_swing), ξ ≈ c_w / (2 J_O2 ω_torsion) with the pendulum and trifilar
        estimates of ω. ``linearize`` reports the damping ratios that result."""
        if not 0 <= xi < 1:
            raise ValueError(f"xi must be in [0, 1), got {xi}")
        length = float(np.mean(params.cable_lengths_m))
        w_swing = np.sqrt(params.g_m_s2 / length)
        j_o2 = params.J2_kgm2[2] + params.m2_kg * params.c2_m**2
        k_t = params.m2_kg * params.g_m_s2 * params.r1_m * params.r2_m / params.drop_m
        w_torsion = np.sqrt(k_t / j_o2)
        return cls(2 * xi * params.m2_kg * w_swing, 2 * xi * j_o2 * w_torsion)

    def vector(self) -> np.ndarray:
        return np.array([self.c_v, self.c_w])


@dataclass(frozen=True)
class Model:
    """The belt model with its parameter vector, over the generated functions."""

    params: BeltParams
    damping: Damping = Damping()

    @cached_property
    def gen(self):
        return codegen.load_generated()

    @cached_property
    def p(self) -> np.ndarray:
        return self.params.vector()

    @cached_property
    def d(self) -> np.ndarray:
        return self.damping.vector()

    def rhs(self, x: np.ndarray, a: np.ndarray, beta: float = BAUMGARTE_RATE) -> np.ndarray:
        """ẋ for x = [q, q̇] and the rotor input a = [α, α̇, α̈]."""
        return self.gen.rhs(x, a, self.p, self.d, beta)

    def accel(self, x: np.ndarray, a: np.ndarray, beta: float = BAUMGARTE_RATE):
        """(q̈, λ) from the KKT system."""
        qdd, lam = np.empty(6), np.empty(3)
        self.gen.accel(x[:6], x[6:], a, self.p, self.d, beta, qdd, lam)
        return qdd, lam

    def observe(self, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        """[x_P, y_P, R13, R23, R33, energy T+V, kinetic T, c_A, c_B, c_C] at one state."""
        out = np.empty(10)
        self.gen.observe(x[:6], x[6:], a, self.p, self.d, out)
        return out

    def project_velocity(self, x: np.ndarray, a: np.ndarray) -> np.ndarray:
        """The state with q̇ replaced by its impulsive projection on the cable constraints."""
        return np.concatenate([x[:6], self.gen.project_velocity(x[:6], x[6:], a, self.p)])

    def constraint_pieces(self, q: np.ndarray, a: np.ndarray):
        c, Cq, ca = np.empty(3), np.empty((3, 6)), np.empty(3)
        self.gen.constraint_pieces(q, a, self.p, c, Cq, ca)
        return c, Cq, ca

    def mass(self, q: np.ndarray) -> np.ndarray:
        M = np.empty((6, 6))
        self.gen.mass(q, self.p, M)
        return M

    def statics(self, q: np.ndarray, lam: np.ndarray, alpha: float = 0.0):
        """(residual C_qᵀλ − f^E, its q-Jacobian K, ∂(C_qᵀλ)/∂α) at rest."""
        res, K, H = np.empty(6), np.empty((6, 6)), np.empty(6)
        self.gen.statics(q, lam, np.array([alpha, 0.0, 0.0]), self.p, res, K, H)
        return res, K, H

    def damping_matrices(self, q: np.ndarray):
        """(D, E): the linear damping force is −D q̇ + E α̇."""
        D, E = np.empty((6, 6)), np.empty(6)
        self.gen.damping(q, self.p, self.d, D, E)
        return D, E

    def look_jacobian(self, q: np.ndarray) -> np.ndarray:
        """∂[x_P, y_P, R13, R23, R33]/∂q (5 × 6)."""
        J = np.empty((5, 6))
        self.gen.look_jacobian(q, self.p, J)
        return J


def epsilon2_theta2(obs: np.ndarray):
    """ε2 (eq. mod_1b, the buckle's azimuth about Z, before unwrapping) and the paper's
    nutation ϑ2 (angle between z2 and Z) from ``observe`` rows [x_P, y_P, R13, R23, R33, ...]."""
    obs = np.asarray(obs)
    eps = np.arctan2(obs[..., 1], obs[..., 0])
    theta = np.arctan2(np.hypot(obs[..., 2], obs[..., 3]), obs[..., 4])
    return eps, theta
