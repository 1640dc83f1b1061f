"""The move-aware strategy's row in the paper's PTP table (``flyingbelt reproduce``).

The paper's move is one increment, so the router sends it to one class only: the row is that
class's shaper run like every other shaped row of ``scenarios`` (same stepper, same metrics).
"""

from __future__ import annotations

from flyingbelt.model.simulate import simulate
from flyingbelt.modes import ModalSet
from flyingbelt.params import BeltParams
from flyingbelt.scenarios import Scenario, metrics, motion_for
from flyingbelt.shaping import Shaper
from flyingbelt.shaping.turns import has_swing

ROW = "move_aware_swift (ours)"


def add_move_aware_row(params: BeltParams, sc: Scenario, modes: ModalSet, results: dict,
                       shapers: dict[str, Shaper]) -> None:
    """Add ``moves.strategy.best``'s row to ``results`` (and its class shaper to ``shapers``);
    nothing when the modes name no swing (then there is no turn to be aware of)."""
    from flyingbelt.moves.strategy import best

    if not has_swing(modes):
        return
    shapers[ROW] = best(modes, sc.ts_s).shaper_for(sc.move_rad)
    motion, report = motion_for(ROW, sc, shapers)
    res = simulate(params, motion, sc.t_end_s, rtol=1e-8, atol=1e-11)
    results[ROW] = (res, metrics(ROW, res, sc.settle_rad), report)
