"""The figures of move-aware shaping: settle time against move size, robustness to the true
frequencies, and streamed targets — for constant velocity, h2, h2_turns and the move-aware
strategies; and α − ε2 during a turn on the nonlinear model beside the designs' models of it."""

from __future__ import annotations

import numpy as np

from flyingbelt.model.linear import linearize
from flyingbelt.modes import ModalSet
from flyingbelt.moves.deflection import deflection_matrix, participations
from flyingbelt.moves.evaluate import (
    DEFAULT_SCENARIO,
    TS_S,
    reference,
    run_targets,
    settle_move,
    step_targets,
)
from flyingbelt.moves.settle import MoveSettle, move_settle
from flyingbelt.moves.strategy import MoveStrategy, move_aware, single
from flyingbelt.moves.turn_deflection import TurnDeflection
from flyingbelt.params import BeltParams
from flyingbelt.planning import stepper
from flyingbelt.scenarios import Scenario
from flyingbelt.shaping import Shaper
from flyingbelt.units import DEG


def strategies(modes: ModalSet, ts_s: float = 0.01, s_f: float = 0.15, robust: bool = False,
               direct: bool = False, weights: tuple[float, ...] | None = None) -> dict:
    """The strategies compared: {name: "constant_velocity" | MoveStrategy}, with
    ``move_aware_minimax``, ``move_aware_gentle`` (its deflection weighted by ``weights``, the
    modes' participations) and ``move_aware_swift`` (``strategy.best``) last; with ``robust`` also
    ``move_aware_robust`` (its large class ZVDD on the torsion), with ``direct`` also
    ``move_aware_direct`` (its large class from ``moves.direct``)."""
    from flyingbelt.device.strategies import build_strategy  # the registry a board is given

    out: dict = {"constant_velocity": "constant_velocity"}
    for n in ("h2", "h2_turns", "move_aware"):
        out[n] = build_strategy(n, modes, ts_s, s_f, weights)
    if robust:  # not a board setting: the turn-node class at ZVDD, for comparison
        out["move_aware_robust"] = move_aware(modes, ts_s, s_f, order=2)
    for n in ("move_aware_direct",) * direct + ("move_aware_minimax", "move_aware_gentle",
                                                 "move_aware_swift"):
        out[n] = build_strategy(n, modes, ts_s, s_f, weights)
    return out


def settle_curve(params: BeltParams, strats: dict, moves_deg, t_end_s: float = 20.0,
                 progress=None) -> dict[str, list[MoveSettle]]:
    """{strategy: [settle of a rest-to-rest move of each size]}."""
    out: dict[str, list[MoveSettle]] = {name: [] for name in strats}
    for d in moves_deg:
        for name, s in strats.items():
            out[name].append(settle_move(params, s, d * DEG, t_end_s))
            if progress is not None:
                progress.update(1)
    return out


def shaper_end_s(strategy, move_rad: float) -> float:
    """When a single move's reference stops changing: the shaper's length (3 s + the rate
    limiter's time for constant velocity at 60°/s)."""
    if isinstance(strategy, MoveStrategy):
        return strategy.shaper_for(move_rad).duration_s
    return abs(move_rad) / (60 * DEG)


def true_frequencies(params: BeltParams, strats: dict, factors, move_deg: float = 180.0,
                     t_end_s: float = 20.0, progress=None, sc: Scenario = DEFAULT_SCENARIO
                     ) -> dict[str, list[tuple[float, MoveSettle]]]:
    """Everything planned for ``params``, run on belts whose frequencies are × ``factor``
    (cables of l/factor²). Residuals are pk-pk after the shaper's end.
    {strategy: [(true torsion ω / design ω, settle)]}."""
    torsion = linearize(params).modal_set()[-1].omega
    out: dict[str, list[tuple[float, MoveSettle]]] = {name: [] for name in strats}
    for f in factors:
        belt = params.replace(cable_lengths_m=tuple(lc / f**2 for lc in params.cable_lengths_m))
        ratio = linearize(belt).modal_set()[-1].omega / torsion
        for name, s in strats.items():
            res = run_targets(belt, s, [(0.0, move_deg * DEG)], t_end_s, sc)
            out[name].append((ratio, move_settle(res, move_deg * DEG)))
            if progress is not None:
                progress.update(1)
    return out


def streamed(params: BeltParams, strats: dict, moves: list[tuple[float, float]],
             t_end_s: float = 25.0) -> dict[str, MoveSettle]:
    """Targets arriving mid-move: settle (from t = 0) on the last target, per strategy."""
    return {name: move_settle(run_targets(params, s, moves, t_end_s), moves[-1][1])
            for name, s in strats.items() if isinstance(s, MoveStrategy)}


def limited_ticks(strategy, moves: list[tuple[float, float]], t_end_s: float = 25.0,
                  sc: Scenario = DEFAULT_SCENARIO) -> int:
    """How many ticks the stage model's follower fell back to its trapezoid (a limit would
    break) on the timed targets ``moves``: where the shaped reference is not followed exactly."""
    t = np.arange(0.0, t_end_s + TS_S / 2, TS_S)
    targets = step_targets(t, moves)
    _, report = stepper(t, reference(strategy, t, targets, sc), *sc.stepper_limits,
                        mode=sc.stepper_mode, rest_rad=targets)
    return round(report.limited_s / TS_S)


def deflection_models(params: BeltParams, shaper: Shaper, move_rad: float, weights=None,
                      window_s: float = 12.0) -> dict[str, np.ndarray]:
    """α − ε2 [rad] at the ticks 1..N of a move of ``move_rad`` through one class shaper: on
    the nonlinear model through the stepper model (``"nonlinear"``) and as the designs model
    it, the linear map (``"linear"``, ``moves.deflection``) and the turn model (``"turn"``,
    ``moves.turn_deflection``), a tick earlier (the stage reaches each sample a tick late).
    ``weights``: the participations (default: fitted to the belt's linear model)."""
    lin = linearize(params)
    modes = lin.modal_set()
    weights = participations(lin, modes) if weights is None else weights
    res = run_targets(params, single(shaper), [(0.0, move_rad)], window_s)
    sim = (res.torsion_error - res.torsion_error[0])[1:]
    n = sim.size
    linear = move_rad * deflection_matrix(modes, shaper.ts_s, shaper.n, window_s, weights)
    turn = TurnDeflection(modes, shaper.ts_s, shaper.n, window_s, weights)
    return {"nonlinear": sim, "linear": (linear @ shaper.taps)[:n],
            "turn": turn(shaper.taps, move_rad)[:n]}
