"""A second, independent derivation of the belt's small oscillations (for cross-checks).

Nothing here comes from ``symbolic``: numpy geometry only, a different orientation
parametrisation (the rotation vector), and *minimal* coordinates s = (X, Y, yaw) of the belt —
for each s, Newton's method solves the three cable constraints for (Z, two tilt angles). The
equilibrium minimises the potential V(s); the stiffness is the finite-difference Hessian of V,
the mass matrix comes from finite-difference velocities of the CoM and of the orientation.
No Lagrange multipliers, no constraint Jacobians, no Euler angles.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from flyingbelt.params import BeltParams


class MinimalBelt:
    """The belt under the rotor at α = 0, described by s = (X, Y, yaw)."""

    def __init__(self, params: BeltParams) -> None:
        self.p = params
        k = 2 * np.pi * np.arange(3) / 3
        self.anchors = params.r1_m * np.stack([np.cos(k), np.sin(k), 0 * k], axis=1)
        self.attach = params.r2_m * np.stack(
            [np.cos(k - params.kappa_rad), np.sin(k - params.kappa_rad), 0 * k], axis=1)
        self.lengths = np.array(params.cable_lengths_m)
        self._guess = np.array([-params.drop_m, 0.0, 0.0])

    def pose(self, s: np.ndarray) -> tuple[np.ndarray, Rotation]:
        """Centre O2 and orientation for minimal coordinates s; the dependent ones (Z and the
        tilt part of the rotation vector) solve the cable constraints."""
        x, y, yaw = s

        def residual(u):
            centre = np.array([x, y, u[0]])
            rot = Rotation.from_rotvec([u[1], u[2], 0.0]) * Rotation.from_euler("z", yaw)
            pts = centre + rot.apply(self.attach)
            return np.linalg.norm(pts - self.anchors, axis=1) - self.lengths

        u = self._guess.copy()
        for _ in range(30):
            r = residual(u)
            if np.max(np.abs(r)) < 1e-15:
                break
            h = 1e-7
            J = np.column_stack([(residual(u + h * e) - residual(u - h * e)) / (2 * h)
                                 for e in np.eye(3)])
            u = u - np.linalg.solve(J, r)
        rot = Rotation.from_rotvec([u[1], u[2], 0.0]) * Rotation.from_euler("z", yaw)
        return np.array([x, y, u[0]]), rot

    def com(self, s: np.ndarray) -> np.ndarray:
        centre, rot = self.pose(s)
        return centre + rot.apply([self.p.c2_m, 0.0, 0.0])

    def potential(self, s: np.ndarray) -> float:
        return self.p.m2_kg * self.p.g_m_s2 * self.com(s)[2]


def frequencies(params: BeltParams, h: float = 3e-4) -> np.ndarray:
    """Natural frequencies [rad/s] of the belt, sorted, from the minimal-coordinate model."""
    belt = MinimalBelt(params)
    s_eq = minimize(belt.potential, np.zeros(3), method="Nelder-Mead",
                    options={"xatol": 1e-12, "fatol": 1e-16, "maxiter": 4000}).x
    # polish the minimum with Newton steps on the finite-difference gradient and Hessian
    for _ in range(3):
        grad, K = _grad_hess(belt.potential, s_eq, h)
        s_eq = s_eq - np.linalg.solve(K, grad)
    _, K = _grad_hess(belt.potential, s_eq, h)
    M = _mass(belt, s_eq, h)
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return np.sqrt(np.sort(w2))


def _grad_hess(f, x, h):
    n = len(x)
    E = np.eye(n) * h
    f0 = f(x)
    grad = np.array([(f(x + E[i]) - f(x - E[i])) / (2 * h) for i in range(n)])
    H = np.empty((n, n))
    for i in range(n):
        H[i, i] = (f(x + E[i]) - 2 * f0 + f(x - E[i])) / h**2
        for j in range(i):
            H[i, j] = H[j, i] = (f(x + E[i] + E[j]) - f(x + E[i] - E[j])
                                 - f(x - E[i] + E[j]) + f(x - E[i] - E[j])) / (4 * h * h)
    return grad, H


def _mass(belt: MinimalBelt, s: np.ndarray, h: float) -> np.ndarray:
    """M_ij = m ∂r_c/∂s_i · ∂r_c/∂s_j + ω_iᵀ J ω_j (ω_i: body-axis angular velocity per unit
    ṡ_i), by central differences of the pose."""
    _, rot0 = belt.pose(s)
    v, w = [], []
    for e in np.eye(3) * h:
        v.append((belt.com(s + e) - belt.com(s - e)) / (2 * h))
        _, rp = belt.pose(s + e)
        _, rm = belt.pose(s - e)
        w_global = (rp * rm.inv()).as_rotvec() / (2 * h)
        w.append(rot0.inv().apply(w_global))
    v, w = np.array(v), np.array(w)
    J = np.diag(belt.p.J2_kgm2)
    return belt.p.m2_kg * v @ v.T + w @ J @ w.T
