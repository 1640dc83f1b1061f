"""What the point-to-point goals cost while the belt tracks visitors: the calm class
(``flyingbelt.moves.calm``, the least deflection while turning that still settles every move by
5.4 s) against h2_turns, the gentle class (the board's default, 7 s) and the swift class.

Prints, on the nonlinear model through the stepper model (180°/s, 720°/s²):
* the calm strategy's settle time for 1°..180° (20 s runs), its 180° residual against constant
  velocity's, and 180° on belts whose true frequencies are ±5 % off (pk-pk from 5.4 s on);
* for every strategy, isolated turns: the peak of α − ε2 during 180°, and the mean square of
  α − ε2 over 12 s of 90°, 150° and 180° (what the calm class minimises) against h2_turns's;
* the digital twin's figures on ``--seeds`` (60 s scenes) and two verdicts for the calm
  strategy: against the twin table's own rivals (no shaping, h2, h2_turns) and against every
  strategy here.

Run: .venv/bin/python benchmarks/calm.py [--seeds 0 3 12 44] [--settle-off 0.47 0.38]
(about 2 min, and 20 s per scene)
"""

import argparse
import math
import sys
import warnings

import numpy as np
from tqdm import tqdm
from twin_goal import HEADER, paper_belt, scene_rows, verdict

from flyingbelt.moves.calm import CalmSpec
from flyingbelt.moves.evaluate import run_targets, settle_move
from flyingbelt.moves.settle import move_settle
from flyingbelt.moves.strategy import move_aware_calm
from flyingbelt.moves.sweeps import deflection_models
from flyingbelt.twin.strategies import build
from flyingbelt.units import DEG

MOVES = [1, 5, 10, 20, 30, 45, 50, 60, 75, 90, 105, 120, 135, 150, 165, 180]
RIVALS = ("none", "h2", "h2_turns", "move_aware_gentle", "move_aware_swift")
CALM = "move_aware_calm"


def point_to_point(params, calm) -> None:
    cv = settle_move(params, "constant_velocity", math.pi)
    print("calm strategy, point to point: move [°] | settles [s] | α − ε2 / twist pk-pk after [°]")
    for deg in tqdm(MOVES, desc="moves", file=sys.stderr):
        m = settle_move(params, calm, deg * DEG)
        print(f"  {deg:>3} | {m.settle_s:.2f} | {m.torsion_pkpk_deg:.3f} / {m.twist_pkpk_deg:.3f}")
    m = settle_move(params, calm, math.pi)
    print(f"  180° against constant velocity ({cv.torsion_pkpk_deg:.1f}°): "
          f"{cv.torsion_pkpk_deg / m.torsion_pkpk_deg:.0f}× below")
    for f in (0.95, 1.05):
        belt = params.replace(cable_lengths_m=tuple(c / f**2 for c in params.cable_lengths_m))
        m = move_settle(run_targets(belt, calm, [(0.0, math.pi)], 20.0), math.pi,
                        window_from_s=5.4)
        print(f"  180°, true frequencies ×{f:g}: α − ε2 {m.torsion_pkpk_deg:.2f}°, twist "
              f"{m.twist_pkpk_deg:.2f}° pk-pk from 5.4 s on")


def turn_deflections(params, strategies, weights) -> None:
    print("\nisolated turns, nonlinear model: peak |α − ε2| on the way of 180° [°]; mean square "
          "of α − ε2 over 12 s of 90° / 150° / 180° as a share of h2_turns's")
    ys = {name: {d: deflection_models(params, s.shaper_for(d * DEG), d * DEG,
                                      weights)["nonlinear"] for d in (90, 150, 180)}
          for name, s in strategies.items() if name != "none"}
    ms = {name: {d: float(np.mean(y**2)) for d, y in y_of.items()} for name, y_of in ys.items()}
    for name, y_of in ys.items():
        share = " / ".join(f"{ms[name][d] / ms['h2_turns'][d]:.2f}" for d in y_of)
        print(f"  {name:>18} | {np.max(np.abs(y_of[180])) / DEG:.2f} | {share}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 3, 12, 44])
    ap.add_argument("--settle-off", type=float, nargs=2,
                    default=[math.degrees(b) for b in CalmSpec().settle_off_rad],
                    help="the bounds on 180°'s tail on belts −5 %% and +5 %% off [°, amplitude]")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    params, modes, weights = paper_belt()
    strategies = {n: build(n, modes, weights=weights) for n in RIVALS}
    spec = CalmSpec(settle_off_rad=tuple(math.radians(b) for b in args.settle_off))
    strategies[CALM] = move_aware_calm(modes, weights=weights, spec=spec)
    point_to_point(params, strategies[CALM])
    turn_deflections(params, strategies, weights)
    print(f"\ntwin: {HEADER}")
    for seed in tqdm(args.seeds, desc="scenes", file=sys.stderr):
        rows = scene_rows(params, strategies, seed)
        table = {n: rows[n] for n in ("none", "h2", "h2_turns", CALM)}
        print(f"  against the twin table's strategies: {verdict(table, CALM)}")
        print(f"  against all of them: {verdict(rows, CALM)}")


if __name__ == "__main__":
    main()
