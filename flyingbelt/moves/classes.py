"""One move class's shaper: turn-robust for the moves in [d_lo, d_hi] only.

``shaping.turns.design_for_turns`` makes one shaper good for every move up to 180°. A router
(``flyingbelt.moves.router``) only sends a class its own sizes, so each class's turn node can be
placed for its own range and for true swing frequencies ±``spread`` off the design: the worst
R over that (move, ω) grid is what the node placement minimises.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping import InfeasibleShaperError, Shaper, design
from flyingbelt.shaping.turns import NODE_RANGE, swing_omegas, turn_residual, with_nodes


def worst_residual(taps: np.ndarray, ts_s: float, d_lo: float, d_hi: float, omegas,
                   spread: float = 0.0, n_moves: int = 8) -> float:
    """max R over moves in [d_lo, d_hi] and swing frequencies ω·(1 ± spread) and ω."""
    factors = (1.0,) if spread == 0 else (1.0 - spread, 1.0, 1.0 + spread)
    return max(turn_residual(taps, ts_s, d, w * f) for d in np.linspace(d_lo, d_hi, n_moves)
               for w in omegas for f in factors)


def check_range(d_lo: float, d_hi: float) -> None:
    if not (math.isfinite(d_lo) and math.isfinite(d_hi) and 0 <= d_lo < d_hi <= 2 * math.pi):
        raise ValueError(f"a move class needs 0 ≤ d_lo < d_hi ≤ 2π [rad], got [{d_lo}, {d_hi}]")


def raise_orders(modes: ModalSet, order: int, swing: str = "swing") -> ModalSet:
    """``modes`` with every mode but the swing at robustness ``order`` at least (2: ZVDD)."""
    return ModalSet(tuple(m if m.name.startswith(swing) else
                          Mode(m.omega, m.xi, m.name, m.band, max(m.order, order))
                          for m in modes))


def design_class(modes: ModalSet, ts_s: float, s_f: float, d_lo: float, d_hi: float,
                 spread: float = 0.05, swing: str = "swing", order: int = 0) -> Shaper:
    """The H2 shaper of ``modes`` plus one turn node below the swing, placed to minimise the
    worst turn residual over moves in [d_lo, d_hi] and swing frequencies ±``spread``.
    ``order`` ≥ 2 makes the other modes (the torsion) ZVDD-robust, at ~½ period's length."""
    check_range(d_lo, d_hi)
    modes = raise_orders(modes, order, swing)
    omegas = swing_omegas(modes, swing)
    w_s = min(omegas)
    lo, hi = NODE_RANGE[0] * w_s, NODE_RANGE[1] * w_s

    def cost(node: float) -> float:
        try:
            s = design(with_nodes(modes, [node]), ts_s, s_f)
        except (ValueError, InfeasibleShaperError):
            return math.inf
        return worst_residual(s.taps, ts_s, max(d_lo, d_hi / 8), d_hi, omegas, spread)

    grid = np.linspace(lo, hi, 15)
    values = [cost(w) for w in grid]
    j = int(np.argmin(values))
    r = minimize_scalar(cost, bounds=(grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]),
                        method="bounded", options={"xatol": 1e-3})
    node = float(r.x) if r.fun <= values[j] else float(grid[j])
    final = with_nodes(modes, [node])
    base = design(final, ts_s, s_f)
    return Shaper(base.taps, ts_s, final, "h2_class", base.s_f, base.n_min,
                  meta={"moves_rad": (d_lo, d_hi), "node_rad_s": node, "spread": spread})
