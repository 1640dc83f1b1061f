"""The paper's 12-coordinate ZXZ DAE (eq. mod_1) and our simulation form are the same mechanics.

Cable tensions are coordinate-free and, with gravity, fix the belt's whole acceleration: at
random states the two formulations must give the same three tensions.
"""

import numpy as np
import pytest
import sympy as sp
from scipy.spatial.transform import Rotation

from flyingbelt.model import symbolic as S
from flyingbelt.model.linear import equilibrium
from flyingbelt.model.numeric import Model


@pytest.fixture(scope="module")
def paper_kkt():
    d = S.paper_dae()
    a_t = sp.Function("alpha", real=True)(S.t)
    subs = {a_t.diff(S.t, 2): S.alpha_dd, a_t.diff(S.t): S.alpha_d, a_t: S.alpha}
    mats = [d.M, d.fE + d.fV, d.Cq.subs(subs), d.fD.subs(subs)]
    args = [*d.q, *d.qd, S.alpha, S.alpha_d, S.alpha_dd, *S.params]
    return sp.lambdify(args, mats, cse=True), d


def zxz_state(q, qd, h=1e-6):
    """ZXZ angles and their rates of body 2 from the simulation's ZYX state (the rates by
    central differences of the rotation along the velocity)."""
    def angles(s):
        return Rotation.from_euler("ZYX", s[3:6]).as_euler("ZXZ")
    ang = angles(q)
    rates = ([-1, 1] @ np.unwrap([angles(q - h * qd), angles(q + h * qd)], axis=0)) / (2 * h)
    return ang, rates


def test_geometry_conventions_match():
    # sympy's zyx()/zxz() are scipy's intrinsic "ZYX"/"ZXZ"
    a = np.array([0.3, -0.2, 0.5])
    zyx = np.array(S.zyx(*a), dtype=float)
    zxz = np.array(S.zxz(*a), dtype=float)
    np.testing.assert_allclose(zyx, Rotation.from_euler("ZYX", a).as_matrix(), atol=1e-15)
    np.testing.assert_allclose(zxz, Rotation.from_euler("ZXZ", a).as_matrix(), atol=1e-15)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tensions_agree_between_formulations(paper_kkt, paper, seed):
    f, _ = paper_kkt
    rng = np.random.default_rng(seed)
    model = Model(paper)
    alpha = rng.uniform(-np.pi, np.pi)
    a = np.array([alpha, rng.normal(0, 0.5), rng.normal(0, 0.5)])
    q = equilibrium(paper).rotated(alpha) + np.r_[rng.normal(0, 1e-3, 3), rng.normal(0, 0.02, 3)]
    qd = rng.normal(0, 0.05, 6)
    # put q, q̇ on the constraint manifold of this α, α̇ (Newton on c, then the projection)
    for _ in range(20):
        c, Cq, _ = model.constraint_pieces(q, a)
        q = q - np.linalg.pinv(Cq) @ c
    x = model.project_velocity(np.concatenate([q, qd]), a)
    _, lam = model.accel(x, a, beta=0.0)
    ours = lam * np.array(paper.cable_lengths_m)

    ang, rates = zxz_state(x[:6], x[6:])
    q12 = np.r_[0, 0, 0, 0, 0, alpha, x[:3], ang]
    qd12 = np.r_[0, 0, 0, 0, 0, a[1], x[6:9], rates]
    M, rhs, Cq, fD = (np.array(m, dtype=float) for m in f(*q12, *qd12, *a, *paper.vector()))
    kkt = np.block([[M, Cq.T], [Cq, np.zeros((9, 9))]])
    sol = np.linalg.solve(kkt, np.concatenate([rhs.ravel(), fD.ravel()]))
    theirs = sol[12 + 6:]  # the three cable multipliers = tensions [N] (norm form)
    np.testing.assert_allclose(ours, theirs, rtol=1e-6)


def test_zxz_mass_matrix_is_singular_at_zero_nutation(paper_kkt, paper):
    # why the simulation uses ZYX for the belt: det M2 = m³ Jx Jy Jz sin²ϑ2 → 0 as ϑ2 → 0
    _, d = paper_kkt
    M2 = sp.lambdify([*d.q[6:], *S.params], d.M[6:, 6:])
    m, (jx, jy, jz) = paper.m2_kg, paper.J2_kgm2
    for theta in (0.5, 0.05, 1e-3):
        det = np.linalg.det(np.array(M2(0.1, 0.2, -1.4, 0.3, theta, -0.7, *paper.vector()),
                                     dtype=float))
        assert det == pytest.approx(m**3 * jx * jy * jz * np.sin(theta) ** 2, rel=1e-6)
