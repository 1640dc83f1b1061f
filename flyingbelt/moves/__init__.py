"""Move-aware shaping: every target increment routed by its size to one of K shapers.

* ``router``: the K-FIR router (float64 model and the firmware's float32 arithmetic).
* ``swing``: the turn's swing integrals and their gradients in the taps.
* ``classes``: one move class's turn-robust shaper (a turn node placed for its moves).
* ``direct``: a class shaper from the swing's own conditions, within the stage's limits.
* ``minimax``: a class shaper whose worst swing over ±5 % in the swing frequency is smallest,
  within the stage's limits (``move_aware_minimax``'s large class); with ``Swift``, on nearly
  all of the stage's acceleration and over the class's moves (``move_aware_swift``'s: every
  move settles, 180° in 5.4 s).
* ``deflection``: how far the belt lags its rotor during a move, as a matrix on the taps.
* ``gentle``: a class shaper with the least deflection while turning, half the move done early
  (``move_aware_gentle``'s large class, the board's default: the quietest while tracking),
  designed on ``turn_deflection`` (α − ε2 during a turn, the swing about its dragged rest point).
* ``calm``: the same deflection made small with every move settled by 5.4 s, bounded on the turn
  model itself (``move_aware_calm``: what the point-to-point goals cost while tracking).
* ``trust_region``: the trust-region loop of the sequential convex designs.
* ``strategy``: ``MoveStrategy`` (shapers + edges), ``single``, ``move_aware``,
  ``move_aware_direct``, ``move_aware_minimax``, ``move_aware_gentle``, ``move_aware_swift``,
  ``move_aware_calm`` and ``best`` (the best for a single move: ``move_aware_swift``).
* ``paper_row``: ``move_aware_swift``'s row in ``flyingbelt reproduce``'s table.
* ``sweeps``: the settle curve, true-frequency and streamed-target figures.
* ``settle``: when a move has settled.
* ``evaluate``: moves on the nonlinear model through the stepper model.
"""

from flyingbelt.moves.router import RouterStream, route_filter, route_index, split_targets
from flyingbelt.moves.strategy import MoveStrategy, best, move_aware, single

__all__ = ["MoveStrategy", "RouterStream", "best", "move_aware", "route_filter", "route_index",
           "single", "split_targets"]
