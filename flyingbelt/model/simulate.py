"""Nonlinear simulation of the belt under a prescribed rotor motion α(t).

The index-1 DAE is integrated as an ODE in x = [q, q̇] (the KKT solve of eq. mod_1 in every
right-hand side, Baumgarte-stabilised cables) with DOP853. Where α̇ jumps (a constant-velocity
move starts or stops) the cables react impulsively: integration stops there and q̇ is projected
onto the new velocity constraint before it goes on.
"""

from __future__ import annotations

import itertools
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from tqdm.auto import tqdm

from flyingbelt.model.linear import equilibrium
from flyingbelt.model.numeric import BAUMGARTE_RATE, Damping, Model, epsilon2_theta2
from flyingbelt.params import BeltParams


class SlackCableWarning(UserWarning):
    """A cable's tension fell to zero or below: the rigid-cable model no longer holds."""


@dataclass(frozen=True)
class SimResult:
    """Samples of one simulation; angles in radians, SI units.

    ``alpha`` (3, N) is [α, α̇, α̈]; ``epsilon2`` the buckle's azimuth (eq. mod_1b, unwrapped);
    ``theta2`` the paper's nutation; ``tensions_N`` (3, N); ``cable_residual_m`` (3, N) is
    ‖r1^k − r2^k‖ − l^k; ``energy_J`` is T + V − V_eq.
    """

    t: np.ndarray
    x: np.ndarray
    alpha: np.ndarray
    epsilon2: np.ndarray
    theta2: np.ndarray
    tensions_N: np.ndarray
    cable_residual_m: np.ndarray
    energy_J: np.ndarray
    theta2_eq: float
    nfev: int

    @property
    def torsion_error(self) -> np.ndarray:
        """Residual torsion α − ε2 [rad]."""
        return self.alpha[0] - self.epsilon2

    @property
    def nutation_error(self) -> np.ndarray:
        """ϑ2 − ϑ2(equilibrium) [rad]."""
        return self.theta2 - self.theta2_eq


def _segments(jumps, t0: float, t1: float) -> list[tuple[float, float]]:
    cuts = [t0, *sorted(j for j in jumps if t0 < j < t1), t1]
    return list(itertools.pairwise(cuts))


def simulate(params: BeltParams, motion, t_end_s: float, *, dt_out_s: float = 0.01,
             damping: Damping | None = None, x0: np.ndarray | None = None,
             rtol: float = 1e-9, atol: float = 1e-12, beta: float = BAUMGARTE_RATE,
             progress: bool = False) -> SimResult:
    """Simulate ``params`` under ``motion`` (see ``flyingbelt.model.motion``) from t = 0.

    The belt starts at rest in its equilibrium under α(0) unless ``x0`` = [q, q̇] is given.
    Outputs are sampled every ``dt_out_s``.
    """
    if not (np.isfinite(t_end_s) and t_end_s > 0):
        raise ValueError(f"t_end_s must be > 0, got {t_end_s}")
    if not (np.isfinite(dt_out_s) and 0 < dt_out_s <= t_end_s):
        raise ValueError(f"dt_out_s must be in (0, t_end_s], got {dt_out_s}")
    model = Model(params, damping or Damping())
    eq = equilibrium(params)
    a0 = motion.eval3(0.0)
    x = np.concatenate([eq.rotated(a0[0]), np.zeros(6)]) if x0 is None else np.array(x0, float)
    if not np.all(np.isfinite(x)) or x.shape != (12,):
        raise ValueError("x0 must be 12 finite numbers [q, q̇]")
    x = model.project_velocity(x, a0)
    n_out = round(t_end_s / dt_out_s) + 1
    t_out = np.linspace(0.0, t_end_s, n_out)
    xs = np.empty((n_out, 12))
    nfev = 0
    segments = _segments(motion.jumps, 0.0, t_end_s)
    bar = tqdm(total=t_end_s, unit="s", disable=not progress, desc="simulate",
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s")
    for i, (ta, tb) in enumerate(segments):
        seg = motion.segment(ta, tb)
        x = model.project_velocity(x, seg.eval3(ta)) if i else x
        last = i == len(segments) - 1
        mask = (t_out >= ta) & ((t_out <= tb) if last else (t_out < tb))

        def fun(t, y, seg=seg):
            return model.rhs(y, seg.eval3(t), beta)

        sol = solve_ivp(fun, (ta, tb), x, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True)
        if not sol.success:
            raise RuntimeError(f"integration failed at t = {sol.t[-1]:.3f} s: {sol.message}")
        nfev += sol.nfev
        if mask.any():
            xs[mask] = sol.sol(t_out[mask]).T
        x = sol.y[:, -1]
        bar.update(tb - ta)
    bar.close()
    return _observe(model, motion, t_out, xs, eq, nfev)


def _observe(model: Model, motion, t, xs, eq, nfev) -> SimResult:
    a = motion(t)
    obs = np.array([model.observe(x, a[:, k]) for k, x in enumerate(xs)])
    lam = np.array([model.accel(x, a[:, k])[1] for k, x in enumerate(xs)])
    lengths = np.array(model.params.cable_lengths_m)
    tensions = (lam * lengths).T
    residual = (np.sqrt(np.maximum(2 * obs[:, 7:10] + lengths**2, 0.0)) - lengths).T
    eps, theta = epsilon2_theta2(obs)
    eps = np.unwrap(eps)
    # ε2 starts on the branch nearest α(0), so that α − ε2 is a small angle
    eps += 2 * np.pi * np.round((a[0, 0] - eps[0]) / (2 * np.pi))
    v_eq = model.observe(np.concatenate([eq.q, np.zeros(6)]), np.zeros(3))[5]
    _warn_slack(t, tensions)
    return SimResult(t, xs, a, eps, theta, tensions, residual, obs[:, 5] - v_eq,
                     eq.theta2, nfev)


def _warn_slack(t: np.ndarray, tensions: np.ndarray) -> None:
    for k, name in enumerate("ABC"):
        slack = np.flatnonzero(tensions[k] <= 0)
        if slack.size:
            warnings.warn(SlackCableWarning(
                f"cable {name} slack at t = {t[slack[0]]:.3f} s "
                f"(tension {tensions[k, slack[0]]:.3g} N): the rigid-cable model does not hold"),
                stacklevel=3)
