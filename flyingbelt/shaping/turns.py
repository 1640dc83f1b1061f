"""Turn-robust shaping: the swing a large turn leaves behind, which the linear theory misses.

The belt's centre of mass hangs ρ off the rotor axis (the CoM offset c2 and the tilt it causes:
31.7 mm on the paper's belt), so its rest position under the rotor at α is ρ·e^{iα}: a turn
drags it along an arc. Seen as an isotropic pendulum (the swing, ω_s) about that moving rest
point, the free swing left after a rest-to-rest move of D, per metre of ρ, is

    R(D) = (|I₊| + |I₋|) / 2,    I± = ∫ e^{∓iω_s t} d(e^{iα(t)}),    α = D · (step response).

For a small D, e^{iα} ≈ 1 + iα and I± ≈ iD·H(±iω_s) = 0 for any shaper of the mode: the
paper's (linear) design. For D = 180° it is not: I₊ samples the shaper's spectrum along the
chirp ω_s − α̇(t), below the mode, where Algorithm 1's shaper does not suppress. The remedy
here adds zero-vibration conditions at "turn nodes" below ω_s, placed to minimise the worst
R over all moves up to ``max_move_rad``; each node lengthens the shaper by about one half
period of the node. The model (``flyingbelt.model.linear.turn_geometry``) gives ρ and the
buckle's radius, which turn R into metres of swing and degrees of ε2.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize, minimize_scalar

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import InfeasibleShaperError, Shaper, design, design_time_optimal
from flyingbelt.units import rad2deg

#: Turn nodes stay within this fraction range of ω_s (below it, apart from it).
NODE_RANGE = (0.3, 0.97)
NODE_NAME = "turn node"


def turn_residual_path(t_s: np.ndarray, alpha_rad: np.ndarray, omega_rad_s: float) -> float:
    """R for any sampled rest-to-rest rotor path α(t) (from rest at t_s[0]): the swing
    amplitude it leaves, per metre of the CoM's offset ρ (dimensionless)."""
    d = np.diff(np.concatenate([[np.exp(1j * alpha_rad[0])], np.exp(1j * alpha_rad)]))
    i_plus = np.sum(d * np.exp(-1j * omega_rad_s * t_s))
    i_minus = np.sum(d * np.exp(1j * omega_rad_s * t_s))
    return float(abs(i_plus) + abs(i_minus)) / 2


def turn_residual(taps: np.ndarray, ts_s: float, move_rad: float, omega_rad_s: float) -> float:
    """R(D) of a move of ``move_rad`` through ``taps`` (the shaper's staircase from rest)."""
    alpha = move_rad * np.concatenate([[0.0], np.cumsum(taps)])
    return turn_residual_path(ts_s * np.arange(-1, alpha.size - 1), alpha, omega_rad_s)


def worst_turn_residual(shaper: Shaper, omegas, max_move_rad: float, n_moves: int = 18
                        ) -> float:
    """max R(D) over moves 0 < D ≤ ``max_move_rad`` (R is even in D) and the swing ``omegas``."""
    moves = np.linspace(max_move_rad / n_moves, max_move_rad, n_moves)
    return max(turn_residual(shaper.taps, shaper.ts_s, d, w) for d in moves for w in omegas)


def has_swing(modes: ModalSet, swing: str = "swing") -> bool:
    """Whether a mode's name starts with ``swing`` (the modes a turn drags along)."""
    return any(m.name.startswith(swing) for m in modes)


def swing_omegas(modes: ModalSet, swing: str = "swing") -> list[float]:
    """The swing modes' frequencies: those whose name starts with ``swing``."""
    out = [m.omega for m in modes if m.name.startswith(swing)]
    if not out:
        names = ", ".join(repr(m.name) for m in modes)
        raise ValueError(f"no mode named {swing!r}... among {names}: name the swing mode(s)")
    return out


def with_nodes(modes: ModalSet, nodes) -> ModalSet:
    """``modes`` plus a zero-vibration (order 0) condition at each node [rad/s]."""
    extra = [Mode(float(w), 0.0, NODE_NAME, None, 0) for w in nodes]
    return ModalSet(tuple(sorted([*modes, *extra], key=lambda m: m.omega)))


def design_for_turns(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
                     max_move_rad: float = math.pi, level: float = 0.02, max_nodes: int = 3,
                     time_optimal: bool = False, swing: str = "swing") -> Shaper:
    """The shortest-found shaper whose worst turn residual R over moves up to ``max_move_rad``
    is ≤ ``level``: 1, 2, … ``max_nodes`` turn nodes below the lowest swing mode, placed by
    minimising that worst R. ``time_optimal`` gives the LP's shaper with the same nodes.
    Raises ``ValueError`` if ``max_nodes`` cannot reach ``level``."""
    if not (math.isfinite(max_move_rad) and 0 < max_move_rad <= 2 * math.pi):
        raise ValueError(f"max_move_rad must be in (0, 2π], got {max_move_rad!r}")
    if not (math.isfinite(level) and level > 0):
        raise ValueError(f"level must be > 0, got {level!r}")
    omegas = swing_omegas(modes, swing)
    w_s = min(omegas)
    lo, hi = NODE_RANGE[0] * w_s, NODE_RANGE[1] * w_s

    def shaper_for(nodes) -> Shaper:
        return design(with_nodes(modes, nodes), ts_s, s_f)

    def cost(nodes) -> float:
        if np.any(np.asarray(nodes) < lo) or np.any(np.asarray(nodes) > hi):
            return math.inf
        try:
            return worst_turn_residual(shaper_for(nodes), omegas, max_move_rad)
        except (ValueError, InfeasibleShaperError):  # nodes merged with each other, too long
            return math.inf

    nodes: list[float] = []
    best = math.inf
    for _ in range(max_nodes):
        nodes, best = _place(cost, nodes, lo, hi)
        if best <= level:
            break
    else:
        raise ValueError(
            f"{max_nodes} turn nodes leave a turn residual of {best:.3g} > level {level:g} for "
            f"moves up to {rad2deg(max_move_rad):.0f}°: allow more nodes or a larger level")
    final = with_nodes(modes, nodes)
    base = design_time_optimal(final, ts_s) if time_optimal else design(final, ts_s, s_f)
    kind = "time_optimal_turns" if time_optimal else "h2_turns"
    return Shaper(base.taps, ts_s, final, kind, base.s_f, base.n_min)


def _place(cost, nodes: list[float], lo: float, hi: float) -> tuple[list[float], float]:
    """One more node: scan it over [lo, hi] with the others fixed, refine the scan's best by
    a bounded scalar search, then polish all nodes together (Nelder–Mead)."""
    grid = np.linspace(lo, hi, 25)
    values = [cost(sorted([*nodes, w])) for w in grid]
    j = int(np.argmin(values))
    a, b = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    r = minimize_scalar(lambda w: cost(sorted([*nodes, w])), bounds=(a, b), method="bounded",
                        options={"xatol": 1e-4})
    start = sorted([*nodes, float(r.x)])
    if len(start) == 1:
        return start, float(r.fun)
    polished = minimize(lambda x: cost(sorted(x)), start, method="Nelder-Mead",
                        options={"xatol": 1e-4, "fatol": 1e-6, "maxfev": 200})
    if polished.fun < r.fun:
        return sorted(float(x) for x in polished.x), float(polished.fun)
    return start, float(r.fun)
