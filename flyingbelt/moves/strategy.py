"""A move-aware strategy: K shapers and the K − 1 move sizes that separate them.

``best`` (``move_aware_swift``): the plain H2 shaper up to 60° and the swift class
(``moves.minimax`` with ``Swift``) above: every move of 1°..180° settles within 0.5°, 180° in
5.4 s, ≥ 100× below constant velocity and within 1° with the true frequencies ±5 % off, on
nearly all of the stage's acceleration (the follower's quantised tracking).

``move_aware_minimax``: the same class problem for the 180° move alone, on the whole-step
acceleration margin (half of a_max): 6.3 s for the same goals.

``move_aware_gentle``: the plain H2 shaper up to the largest move the stage follows through it
exactly (23° for the paper's belt model) and the gentle class above (``moves.gentle``): on the
digital twin the quietest while the belt tracks visitors, within 0.3 s of H2's lag behind
them — the board's default (``flyingbelt.device.strategies``).

``move_aware``: the paper's H2 shaper for increments up to ``edge`` (60°: there its turn
residual is ≤ 0.024 per metre of CoM offset, ~0.25° of α − ε2), and one turn-robust class
shaper (``moves.classes``, s_f = 0.15, its node placed for 60°..180° and swing frequencies
±5 %) for everything larger. Smaller s_f shortens that shaper (0.05: 5.87 s instead of 6.43 s)
but its steeper taps are more than the follower can track at 720°/s²: 2.2° of twist after 180°
(``benchmarks/moves.py`` measures both).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from flyingbelt.modes import ModalSet
from flyingbelt.moves.calm import CalmSpec, design_calm
from flyingbelt.moves.classes import design_class
from flyingbelt.moves.direct import design_direct
from flyingbelt.moves.gentle import GentleSpec, design_gentle
from flyingbelt.moves.minimax import QUANTISED_A_MARGIN, Limits, Swift, design_minimax
from flyingbelt.moves.router import check_edges, route_filter, route_index
from flyingbelt.shaping import Shaper, design
from flyingbelt.units import DEG

DEFAULT_EDGE = 60 * DEG
DEFAULT_SF_LARGE = 0.15
GENTLE = GentleSpec()
CALM = CalmSpec()


@dataclass(frozen=True)
class MoveStrategy:
    """Shapers (one per class, smallest moves first) and the edges between classes [rad]."""

    shapers: tuple[Shaper, ...]
    edges_rad: tuple[float, ...]
    name: str = "move_aware"

    def __post_init__(self) -> None:
        check_edges(self.edges_rad, len(self.shapers))
        if len({s.ts_s for s in self.shapers}) != 1:
            raise ValueError("all classes' shapers must share one Ts")

    @property
    def ts_s(self) -> float:
        return self.shapers[0].ts_s

    def shaper_for(self, move_rad: float) -> Shaper:
        """The class shaper a single increment of ``move_rad`` is routed to."""
        return self.shapers[route_index(move_rad, self.edges_rad)]

    @property
    def taps_per_tick(self) -> int:
        """The FIR work per tick: Σ n_k multiply-adds."""
        return sum(s.n for s in self.shapers)

    def filter(self, targets: np.ndarray, initial: float | None = None) -> np.ndarray:
        return route_filter(self.shapers, self.edges_rad, targets, initial)


def single(shaper: Shaper, name: str | None = None) -> MoveStrategy:
    """One shaper for every move (K = 1): the router reduces to the plain FIR."""
    return MoveStrategy((shaper,), (), name or shaper.kind)


def move_aware(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
               edge_rad: float = DEFAULT_EDGE, s_f_large: float = DEFAULT_SF_LARGE,
               max_move_rad: float = math.pi, spread: float = 0.05, order: int = 0
               ) -> MoveStrategy:
    """K = 2: the plain H2 shaper up to ``edge_rad``, a class shaper for (edge, max_move]
    (``order`` = 2: its torsion ZVDD-robust, for true frequencies further off)."""
    small = design(modes, ts_s, s_f)
    large = design_class(modes, ts_s, s_f_large, edge_rad, max_move_rad, spread, order=order)
    name = "move_aware" if order < 2 else "move_aware_robust"
    return MoveStrategy((small, large), (edge_rad,), name)


#: Taps of the direct class shaper for 180° at 180°/s, 720°/s² (the shortest length, in steps
#: of 5 taps, whose SCP converged on the paper's belt: ``benchmarks/moves.py`` reports it).
DIRECT_TAPS = 580


def move_aware_direct(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
                      edge_rad: float = DEFAULT_EDGE, max_move_rad: float = math.pi,
                      limits: tuple[float, float] = (180 * DEG, 720 * DEG),
                      n_taps: int = DIRECT_TAPS) -> MoveStrategy:
    """K = 2: the plain H2 shaper up to ``edge_rad``; above it the direct class shaper
    (``moves.direct``: the swing cancelled at ``max_move_rad`` within the stage's limits)."""
    small = design(modes, ts_s, s_f)
    large, _ = design_direct(modes, ts_s, n_taps, max_move_rad, max_move_rad, *limits)
    return MoveStrategy((small, large), (edge_rad,), "move_aware_direct")


#: Taps of the minimax class shaper (``moves.minimax``) for 180° at 180°/s, 720°/s²: the
#: shortest length, in steps of 4 taps, whose 180° move leaves ≤ 1° of α − ε2 with the true
#: frequencies ±5 % off and is ≥ 100× below constant velocity on the nominal belt
#: (``benchmarks/moves.py`` prints the scan of the worst swing against the length).
MINIMAX_TAPS = 633


def move_aware_minimax(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
                       edge_rad: float = DEFAULT_EDGE, max_move_rad: float = math.pi,
                       limits: tuple[float, float] = (180 * DEG, 720 * DEG),
                       n_taps: int = MINIMAX_TAPS) -> MoveStrategy:
    """K = 2: the plain H2 shaper up to ``edge_rad``; above it the minimax class shaper
    (``moves.minimax``: the worst swing of a ``max_move_rad`` move over swing frequencies
    ±5 % made smallest, the torsion ZVDD, within the stage's limits)."""
    small = design(modes, ts_s, s_f)
    large, _ = design_minimax(modes, ts_s, n_taps, max_move_rad, Limits(*limits))
    return MoveStrategy((small, large), (edge_rad,), "move_aware_minimax")


#: Taps of the swift class (``moves.minimax`` with ``Swift``): 5.4 s, the paper's own H2 transit.
SWIFT_TAPS = 541
SWIFT = Swift()


@functools.lru_cache(maxsize=8)
def move_aware_swift(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
                     edge_rad: float = DEFAULT_EDGE, max_move_rad: float = math.pi,
                     limits: tuple[float, float] = (180 * DEG, 720 * DEG),
                     n_taps: int = SWIFT_TAPS, spec: Swift = SWIFT) -> MoveStrategy:
    """K = 2: the plain H2 shaper up to ``edge_rad``; above it the swift class: the minimax
    problem widened for the follower's quantised tracking (all of the stage's acceleration,
    the rotor may turn back, the worst over moves of 60°..180° and ±5 %, the twist during the
    turn bounded). Every move of 1°..180° settles, 180° in 5.4 s. Cached (seconds)."""
    small = design(modes, ts_s, s_f)
    large, _ = design_minimax(modes, ts_s, n_taps, max_move_rad, Limits(*limits), swift=spec)
    return MoveStrategy((small, large), (edge_rad,), "move_aware_swift")


def followable_move_rad(shaper: Shaper, v_max: float, a_max: float) -> float:
    """The largest move [rad] whose staircase through ``shaper`` keeps the stage's limits
    [rad/s, rad/s²] (the acceleration with ``minimax.QUANTISED_A_MARGIN``), from rest to rest.
    Beyond it the staircase asks for more than the stage can do, and once whole-step rounding
    no longer hides that (about 1.2× on the paper's belt) the follower falls back to its
    trapezoid, a full-acceleration jolt."""
    h = shaper.taps
    dh = np.abs(np.diff(np.concatenate([[0.0], h, [0.0]])))
    return float(min(v_max * shaper.ts_s / np.max(np.abs(h)),
                     QUANTISED_A_MARGIN * a_max * shaper.ts_s**2 / np.max(dh)))


@functools.lru_cache(maxsize=8)
def move_aware_gentle(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
                      edge_rad: float | None = None, weights: tuple[float, ...] | None = None,
                      limits: tuple[float, float] = (180 * DEG, 720 * DEG),
                      spec: GentleSpec = GENTLE) -> MoveStrategy:
    """K = 2: the plain H2 shaper up to ``edge_rad``; above it the gentle class
    (``moves.gentle``: the belt's deflection during the turn made smallest, half the move done
    by 2.7 s, the swing of moves of 60°..180° within |I| ≤ 0.07 for swing frequencies ±5 %).
    The edge is by default the largest move the stage follows through H2 exactly
    (``followable_move_rad``: 23° for the belt model's modes at 720°/s², 24.5° for the
    paper's rounded ones): larger moves go to the gentle class, which deflects the belt less.
    ``weights``: the modes' participations in α − ε2 (``moves.deflection.participations``;
    default: alike). Cached: its design takes about 25 s."""
    small = design(modes, ts_s, s_f)
    if edge_rad is None:
        edge_rad = followable_move_rad(small, *limits)
    large, _ = design_gentle(modes, ts_s, Limits(*limits), spec, weights)
    return MoveStrategy((small, large), (edge_rad,), "move_aware_gentle")


#: The calm strategy's edge: the largest move the point-to-point goal asks to settle within the
#: plain H2 shaper's length; larger moves go to the calm class.
CALM_EDGE = 45 * DEG


@functools.lru_cache(maxsize=8)
def move_aware_calm(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15,
                    weights: tuple[float, ...] | None = None,
                    limits: tuple[float, float] = (180 * DEG, 720 * DEG),
                    spec: CalmSpec = CALM) -> MoveStrategy:
    """K = 2: the plain H2 shaper up to 45°, the calm class above (``moves.calm``: the least
    deflection while turning that still settles every move by 5.4 s). Not a board setting: it
    shows what the point-to-point goals cost while the belt tracks visitors (README, "Digital
    twin"). ``weights``: the modes' participations, as for ``move_aware_gentle``. Cached: its
    design takes about 20 s."""
    small = design(modes, ts_s, s_f)
    large, _ = design_calm(modes, ts_s, Limits(*limits), spec, weights)
    return MoveStrategy((small, large), (CALM_EDGE,), "move_aware_calm")


@functools.lru_cache(maxsize=8)
def best(modes: ModalSet, ts_s: float = 0.01) -> MoveStrategy:
    """The best strategy for a single move: ``move_aware_swift``, every move settled, 180° in
    5.4 s, robust to ±5 % in the true frequencies. The firmware's default is chosen on the twin
    instead (``flyingbelt.device.strategies``)."""
    return move_aware_swift(modes, ts_s)
