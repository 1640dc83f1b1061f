"""Symbolic derivation of the belt's multibody model (paper §IV), in sympy.

Two forms of the same mechanics:

* ``paper_dae()`` — the paper's formulation, as printed: two bodies in absolute coordinates
  q_i = [X_i, Y_i, Z_i, ψ_i, ϑ_i, φ_i] (ZXZ Euler angles: precession, nutation, spin), the five
  rotor constraints, the driving constraint φ1 = α(t), three cable-length constraints
  ‖r1^k − r2^k‖ − l^k = 0, the mass matrix M, the applied (gravity) forces f^E, the quadratic-
  velocity forces f^V, the constraint Jacobian C_q and f^D from double differentiation: the
  index-1 DAE (eq. mod_1). For display, and as a cross-check of the simulation form.

* ``simulation_model()`` — what we integrate. Body 1's six coordinates are eliminated exactly
  by its six constraints (its motion is prescribed: a rotation α(t) about Z), leaving body 2's
  six coordinates and three cable constraints. Body 2 uses **ZYX** angles (yaw, pitch, roll):
  the ZXZ mass matrix has det ∝ sin²ϑ2 and the belt hangs at ϑ2 ≈ 0, where ZXZ is singular,
  while ZYX is singular only at pitch = ±90° (a belt lying on its side). The paper's nutation ϑ2
  is still reported: the angle between z2 and Z, atan2(√(R13² + R23²), R33). The cable
  constraints are written squared, ½(‖d_k‖² − l_k²) = 0 — the same manifold without the square
  root — so that the multiplier gives the tension directly: T_k = λ_k l_k.

Frames: at t = 0 the rotor frame equals the global frame X, Y, Z (Z up). Rotor anchors at
r1·(cos(α + 2πk/3), sin(α + 2πk/3), 0); belt attachments at r2·(cos(2πk/3 − κ), sin(2πk/3 − κ), 0)
in the belt frame, whose x2 axis passes through the buckle P2 = r2·(1, 0, 0); the CoM at
(c2, 0, 0). Gravity −g Z.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import sympy as sp
from tqdm.auto import tqdm

PARAM_NAMES = ("l_A", "l_B", "l_C", "r1", "r2", "c2", "kappa", "m2", "Jx", "Jy", "Jz", "g")
DAMPING_NAMES = ("c_v", "c_w")  # [N s/m] CoM drag, [N m s] drag on rotation relative to rotor

params = sp.symbols(PARAM_NAMES, real=True)
l_A, l_B, l_C, r1, r2, c2, kappa, m2, Jx, Jy, Jz, g = params
c_v, c_w = sp.symbols(DAMPING_NAMES, real=True)
t = sp.Symbol("t", real=True)
# the prescribed rotor motion as three independent inputs: alpha, its rate, its acceleration
alpha, alpha_d, alpha_dd = sp.symbols("alpha alpha_d alpha_dd", real=True)


def rot_x(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def rot_z(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def rot_y(a):
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def zxz(psi, theta, phi):
    """T_i of eq. mod_5 for ZXZ Euler angles (precession ψ, nutation ϑ, spin φ)."""
    return rot_z(psi) * rot_x(theta) * rot_z(phi)


def zyx(yaw, pitch, roll):
    """Rotation matrix for ZYX angles (yaw about Z, pitch about y', roll about x'')."""
    return rot_z(yaw) * rot_y(pitch) * rot_x(roll)


def anchors_body1() -> list[sp.Matrix]:
    """Cable anchors on the rotor, in the rotor frame [m]."""
    return [sp.Matrix([r1 * sp.cos(2 * sp.pi * k / 3), r1 * sp.sin(2 * sp.pi * k / 3), 0])
            for k in range(3)]


def attachments_body2() -> list[sp.Matrix]:
    """Cable attachments on the belt, in the belt frame [m] (κ from attachment A to x2)."""
    return [sp.Matrix([r2 * sp.cos(2 * sp.pi * k / 3 - kappa),
                       r2 * sp.sin(2 * sp.pi * k / 3 - kappa), 0]) for k in range(3)]


def body_omega(R: sp.Matrix, angles, rates) -> sp.Matrix:
    """Angular velocity in body axes, ω̄ = vee(Rᵀ Ṙ), linear in the angle rates."""
    Rdot = sum((R.diff(a) * r for a, r in zip(angles, rates, strict=True)), sp.zeros(3, 3))
    W = sp.simplify(R.T * Rdot)
    return sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])


@dataclass(frozen=True)
class Lagrangian:
    """M(q), f^V(q, q̇) and the pieces they came from, for one rigid body."""

    M: sp.Matrix
    fV: sp.Matrix
    T: sp.Expr
    omega_body: sp.Matrix
    v_com: sp.Matrix


def rigid_body(q, qd, R, u_com, mass, inertia_diag) -> Lagrangian:
    """Kinetic energy of a rigid body with reference point q[:3] and CoM at R·u_com.

    M = ∂²T/∂q̇², and f^V = ∂T/∂q − (∂(M q̇)/∂q) q̇, the quadratic-velocity forces of Lagrange's
    equations M q̈ = f^E + f^V + (constraint forces).
    """
    q, qd = sp.Matrix(q), sp.Matrix(qd)
    r_com = q[:3, 0] + R * u_com
    v_com = r_com.jacobian(q) * qd
    w = body_omega(R, q[3:, 0], qd[3:, 0])
    J = sp.diag(*inertia_diag)
    T = (mass * (v_com.T * v_com)[0] + (w.T * J * w)[0]) / 2
    M = sp.Matrix(6, 6, lambda i, j: sp.diff(T, qd[i], qd[j]))
    M = M.applyfunc(sp.simplify)
    p = M * qd
    fV = sp.Matrix([sp.diff(T, q[i]) for i in range(6)]) - p.jacobian(q) * qd
    return Lagrangian(M, fV, T, w, v_com)


def _cached_derivation(derive):
    """Cache ``derive``'s result per argument values; ``progress=True`` shows a tqdm bar over
    its stages when it actually derives (the first call: several seconds of sympy)."""
    results: dict = {}

    @functools.wraps(derive)
    def wrapper(*args, progress: bool = False, **kwargs):
        key = (args, tuple(sorted(kwargs.items())))
        if key not in results:
            results[key] = derive(*args, progress=progress, **kwargs)
        return results[key]

    return wrapper


def _stages(desc: str, names: tuple[str, ...], progress: bool):
    """A tqdm bar over named stages: ``next(bar)`` before each stage, names as the postfix."""
    bar = tqdm(total=len(names), desc=desc, unit="stage", disable=not progress)
    for name in names:
        bar.set_postfix_str(name)
        yield name
        bar.update()
    bar.close()


# ---------------------------------------------------------------------------------------
# The simulation form
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SimulationModel:
    """Body 2 in ZYX coordinates q = [X, Y, Z, yaw, pitch, roll] (O2, the belt centre).

    M q̈ + C_qᵀ λ = f^E + f^V + f^R,  C_q q̈ = f^D   (eq. mod_1 with body 1 eliminated)

    f^R is optional viscous damping (CoM drag c_v, and drag c_w on the belt's rotation relative
    to the rotor). c(q, α) is the squared cable constraint; f^D = −(C_q q̇)_q q̇ − 2 c_qα α̇ q̇
    − c_αα α̇² − c_α α̈.
    """

    q: sp.Matrix
    qd: sp.Matrix
    M: sp.Matrix
    fE: sp.Matrix
    fV: sp.Matrix
    fR: sp.Matrix
    c: sp.Matrix
    Cq: sp.Matrix
    c_alpha: sp.Matrix
    fD: sp.Matrix
    cdot: sp.Matrix
    R: sp.Matrix
    buckle: sp.Matrix  # P2 in global coordinates
    energy: sp.Expr  # T + V
    kinetic: sp.Expr


@_cached_derivation
def simulation_model(*, progress: bool = False) -> SimulationModel:
    """The derivation (cached); ``progress`` shows its stages (a tqdm bar)."""
    stage = _stages("simulation model", ("belt inertia", "cables", "f^D"), progress)
    next(stage)
    q = sp.Matrix(sp.symbols("X Y Z yaw pitch roll", real=True))
    qd = sp.Matrix(sp.symbols("Xd Yd Zd yawd pitchd rolld", real=True))
    R = zyx(*q[3:, 0])
    body = rigid_body(q, qd, R, sp.Matrix([c2, 0, 0]), m2, (Jx, Jy, Jz))
    r_com = q[:3, 0] + R * sp.Matrix([c2, 0, 0])
    V = m2 * g * r_com[2]
    fE = -sp.Matrix([V]).jacobian(q).T
    # damping: CoM drag, and drag on the rotation relative to the rotor (about Z at rate α̇)
    w_rel = body.omega_body - R.T * sp.Matrix([0, 0, alpha_d])
    fR = -c_v * body.v_com.jacobian(qd).T * body.v_com \
        - c_w * body.omega_body.jacobian(qd).T * w_rel
    next(stage)
    lengths = (l_A, l_B, l_C)
    R1 = rot_z(alpha)
    c = []
    for a1, a2, length in zip(anchors_body1(), attachments_body2(), lengths, strict=True):
        d = q[:3, 0] + R * a2 - R1 * a1
        c.append(((d.T * d)[0] - length**2) / 2)
    c = sp.Matrix(c)
    Cq = c.jacobian(q)
    c_a = c.diff(alpha)
    next(stage)
    fD = -(Cq * qd).jacobian(q) * qd - 2 * c_a.jacobian(q) * qd * alpha_d \
        - c_a.diff(alpha) * alpha_d**2 - c_a * alpha_dd
    cdot = Cq * qd + c_a * alpha_d
    buckle = q[:3, 0] + R * sp.Matrix([r2, 0, 0])
    next(stage, None)
    return SimulationModel(q, qd, body.M, fE, body.fV, fR, c, Cq, c_a, fD, cdot, R, buckle,
                           body.T + V, body.T)


# ---------------------------------------------------------------------------------------
# The paper's form (eq. mod_1), for display and cross-checking
# ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class PaperDAE:
    """The 12-coordinate index-1 DAE of eq. mod_1 with ZXZ angles for both bodies."""

    q: sp.Matrix
    qd: sp.Matrix
    M: sp.Matrix
    fE: sp.Matrix
    fV: sp.Matrix
    c: sp.Matrix
    Cq: sp.Matrix
    fD: sp.Matrix


@_cached_derivation
def paper_dae(J1: tuple[float, float, float] = (1e-3, 1e-3, 2e-3), m1: float = 0.1, *,
              progress: bool = False) -> PaperDAE:
    """The paper's DAE; the rotor's mass properties do not affect the belt (its motion is
    prescribed), so nominal values are used. The driving constraint is φ1 − α(t) = 0.
    Cached; the first call takes ~15 s of sympy, ``progress`` shows its stages (tqdm)."""
    stage = _stages("paper's DAE", ("rotor inertia", "belt inertia", "constraints", "f^D"),
                    progress)
    next(stage)
    q1 = sp.Matrix(sp.symbols("X1 Y1 Z1 psi1 theta1 phi1", real=True))
    q2 = sp.Matrix(sp.symbols("X2 Y2 Z2 psi2 theta2 phi2", real=True))
    qd1 = sp.Matrix(sp.symbols("X1d Y1d Z1d psi1d theta1d phi1d", real=True))
    qd2 = sp.Matrix(sp.symbols("X2d Y2d Z2d psi2d theta2d phi2d", real=True))
    T1, T2 = zxz(*q1[3:, 0]), zxz(*q2[3:, 0])
    b1 = rigid_body(q1, qd1, T1, sp.zeros(3, 1), m1, J1)
    next(stage)
    b2 = rigid_body(q2, qd2, T2, sp.Matrix([c2, 0, 0]), m2, (Jx, Jy, Jz))
    q = sp.Matrix.vstack(q1, q2)
    qd = sp.Matrix.vstack(qd1, qd2)
    M = sp.diag(b1.M, b2.M)
    fV = sp.Matrix.vstack(b1.fV, b2.fV)
    V = m1 * g * q1[2] + m2 * g * (q2[:3, 0] + T2 * sp.Matrix([c2, 0, 0]))[2]
    fE = -sp.Matrix([V]).jacobian(q).T
    next(stage)
    # α(t) as a function of time for the driving constraint
    a_t = sp.Function("alpha", real=True)(t)
    rotor = [q1[0], q1[1], q1[2], q1[3], q1[4], q1[5] - a_t]  # X1^0 = ... = ϑ1^0 = 0
    cables = []
    for a1, a2, length in zip(anchors_body1(), attachments_body2(), (l_A, l_B, l_C),
                              strict=True):
        d = (q1[:3, 0] + T1 * a1) - (q2[:3, 0] + T2 * a2)
        cables.append(sp.sqrt((d.T * d)[0]) - length)
    c = sp.Matrix(rotor + cables)
    Cq = c.jacobian(q)
    c_t = c.diff(t)
    next(stage)
    # c̈ = C_q q̈ + (C_q q̇)_q q̇ + 2 C_qt q̇ + c_tt = 0
    fD = -(Cq * qd).jacobian(q) * qd - 2 * c_t.jacobian(q) * qd - c_t.diff(t)
    next(stage, None)
    return PaperDAE(q, qd, M, fE, fV, c, Cq, fD)
