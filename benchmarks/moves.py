"""Move-aware shaping measured on the nonlinear model through the stepper model (the firmware's
follower at 180°/s, 720°/s²): settle time against move size for constant velocity, h2, h2_turns,
move_aware, move_aware_robust, move_aware_direct, move_aware_minimax, move_aware_gentle (the
board's default) and move_aware_swift; the 180° residual vs constant velocity; belts whose true
frequencies are ±5 % off the design; targets that arrive mid-move (and a visitor-tracking
sequence); the minimax class's length scan, with and without the stage's limits; the swift
class's scan (length, nominal weight, half the acceleration, the old follower rule); and the
design wall time (median of 3, with the plain H2 design as the baseline, median of 5).

Run: .venv/bin/python benchmarks/moves.py   (about 7 min here)
"""

import math
import sys
import warnings

import numpy as np
from timing import median_time
from tqdm import tqdm

from flyingbelt import load_belt, quick
from flyingbelt.model.linear import linearize
from flyingbelt.moves import sweeps
from flyingbelt.moves.deflection import participations
from flyingbelt.moves.minimax import FACTORS, Limits, Swift, design_minimax
from flyingbelt.moves.strategy import (
    MINIMAX_TAPS,
    SWIFT,
    best,
    move_aware,
    move_aware_gentle,
    move_aware_swift,
    single,
)
from flyingbelt.scenarios import Scenario
from flyingbelt.shaping import design
from flyingbelt.units import DEG

MOVES = [1, 2, 5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 80, 90, 100, 110, 120, 135,
         150, 165, 180]
DEFAULT = "move_aware_minimax"
ROUTED = ("move_aware", DEFAULT, "move_aware_gentle", "move_aware_swift")
SCAN_TAPS = [541, 581, 621, 633, 661]
#: A visitor walking round (targets every 0.5 s, 10° apart: the small class), then someone
#: appearing on the other side (a 180° increment: the large class).
VISITOR = [(0.5 * k, 10 * k * DEG) for k in range(1, 10)] + [(5.0, -90 * DEG)]


def _s(v: float) -> str:
    return "never" if math.isinf(v) else f"{v:.2f}"


def main() -> None:
    warnings.simplefilter("ignore")
    belt = load_belt()
    lin = linearize(belt)
    modes = lin.modal_set()
    weights = participations(lin, modes)

    def fresh():
        best.cache_clear()
        move_aware_gentle.cache_clear()
        move_aware_swift.cache_clear()
        return sweeps.strategies(modes, robust=True, direct=True, weights=weights)

    t_design, strats = median_time(fresh, runs=1 if quick() else 3)
    t_h2, _ = median_time(lambda: design(modes, 0.01, 0.15))
    ma = strats["move_aware"]
    print(f"designing the strategies: {t_design:.2f} s (median of 3); the plain H2 alone: "
          f"{1e3 * t_h2:.1f} ms")
    for name, s in strats.items():
        if name == "constant_velocity":
            continue
        print(f"  {name}: classes {[f'{sh.duration_s:.2f} s' for sh in s.shapers]}, edges "
              f"{[round(e / DEG) for e in s.edges_rad]} deg, {s.taps_per_tick} taps per tick")
    moves = [5, 45, 180] if quick() else MOVES
    with tqdm(total=len(moves) * len(strats), desc="settle curve", file=sys.stderr) as bar:
        curve = sweeps.settle_curve(belt, strats, moves, progress=bar)
    print("\nsettle time [s] (0.5°: α arrived, α − ε2 and twist, for ≥ 5 s of a 20 s run) and "
          "α − ε2 pk-pk after the rotor arrived (0.01°) [deg]")
    print("move [deg] | " + " | ".join(f"{n:>17}" for n in strats))
    for i, d in enumerate(moves):
        cells = [f"{_s(curve[n][i].settle_s):>6} {curve[n][i].torsion_pkpk_deg:8.3f}°"
                 for n in strats]
        print(f"{d:10g} | " + " | ".join(f"{c:>17}" for c in cells))
    h2_len = strats["h2"].shapers[0].duration_s
    small = [i for i, d in enumerate(moves) if d <= 45]
    worst_small = {n: max(curve[n][i].settle_s for i in small) for n in ROUTED}
    i180 = moves.index(180)
    shaped_names = [n for n in strats if n != "constant_velocity"]
    cv = curve["constant_velocity"][i180].torsion_pkpk_deg
    for n, w in worst_small.items():
        print(f"\nmoves ≤ 45°: {n} settles by {_s(w)} s (goal ≤ the H2 length {h2_len:.2f} s)")
    for n in ROUTED:
        never = [moves[i] for i, m in enumerate(curve[n]) if math.isinf(m.settle_s)]
        print(f"moves that never settle under {n}: {never or 'none'}")
    for n in shaped_names:
        m = curve[n][i180]
        print(f"180°, {n}: settles at {_s(m.settle_s)} s (goal ≤ 5.4 s), α − ε2 "
              f"{m.torsion_pkpk_deg:.3f}° pk-pk = {cv / m.torsion_pkpk_deg:.0f}× below constant "
              f"velocity (goal ≥ 100×), twist {m.twist_pkpk_deg:.3f}°")
    factors = [0.95, 1.05] if quick() else [0.95, 0.975, 1.0, 1.025, 1.05]
    shaped = {n: s for n, s in strats.items() if n != "constant_velocity"}
    with tqdm(total=len(factors) * len(shaped), desc="true frequencies", file=sys.stderr) as bar:
        rob = sweeps.true_frequencies(belt, shaped, factors, progress=bar)
    print("\n180° on belts whose frequencies are off the design: α − ε2 / twist pk-pk after the "
          "rotor arrived [deg] (goal ≤ 1°)")
    for n, rows in rob.items():
        print(f"{n:>10}: " + ", ".join(f"{100 * (r - 1):+.1f} %: {m.torsion_pkpk_deg:.2f} / "
                                       f"{m.twist_pkpk_deg:.2f}" for r, m in rows))
    cases = {"180° then 150° at 2 s (a −30° increment: the small class)": [(0.0, math.pi),
                                                                           (2.0, 150 * DEG)],
             "180° then 90° at 2 s (−90°: the large class)": [(0.0, math.pi), (2.0, 90 * DEG)],
             "40° then 120° at 1 s (+80°: the large class)": [(0.0, 40 * DEG), (1.0, 120 * DEG)],
             "visitor: 10° every 0.5 s to 90°, then −90° at 5 s": VISITOR}
    print("\nstreamed targets (settle from t = 0 on the last target; α − ε2 pk-pk after arrival; "
          "ticks where the follower fell back to its trapezoid):")
    for label, mv in cases.items():
        got = sweeps.streamed(belt, shaped, mv, t_end_s=30.0)
        print(f"  {label}: " + ", ".join(
            f"{n} {_s(m.settle_s)} s {m.torsion_pkpk_deg:.2f}° "
            f"({sweeps.limited_ticks(shaped[n], mv, 30.0)} ticks limited)" for n, m in got.items()))
    steep = single(move_aware(modes, s_f_large=0.05).shapers[1], "large class, s_f 0.05")
    m = sweeps.settle_move(belt, steep, math.pi)
    print(f"\nwhy s_f = 0.15 for the large class: at s_f = 0.05 it is "
          f"{steep.shapers[0].duration_s:.2f} s long but 180° leaves {m.torsion_pkpk_deg:.2f}° "
          f"α − ε2 and {m.twist_pkpk_deg:.2f}° twist (settles {_s(m.settle_s)} s): its steeper "
          f"taps exceed what the follower tracks at 720°/s²")
    scan(belt, modes)
    swift_scan(belt, modes)
    print(f"move_aware's router: {ma.taps_per_tick} multiply-adds per tick at most "
          f"({np.sum([s.n for s in ma.shapers]) * 4 / 1024:.1f} KiB of float32 taps)")


def scan(belt, modes) -> None:
    """The minimax class against its length: its worst swing integral over ω_s ±5 % within the
    stage's limits and without them (×30), and what the nonlinear model makes of the first."""
    lim = Limits(180 * DEG, 720 * DEG)
    free = Limits(30 * lim.v_max, 30 * lim.a_max)
    taps = SCAN_TAPS[1:4] if quick() else SCAN_TAPS
    print(f"\nthe minimax class against its length (worst |I±| at 180°, ω_s × {FACTORS}); its "
          "180° move on the nonlinear model, nominal and ±5 %:")
    print("taps | worst |I| within the limits | without them | settle [s] | α − ε2 pk-pk "
          "nominal / −5 % / +5 % [deg]")
    for n in tqdm(taps, desc="length scan", file=sys.stderr):
        shaper, worst = design_minimax(modes, 0.01, n, math.pi, lim)
        _, worst_free = design_minimax(modes, 0.01, n, math.pi, free)
        s = single(shaper, "minimax")
        nominal = sweeps.settle_move(belt, s, math.pi)
        rob = sweeps.true_frequencies(belt, {"m": s}, [0.95, 1.05])["m"]
        mark = " (move_aware_minimax)" if n == MINIMAX_TAPS else ""
        print(f"{n:4d} | {worst:.3f} | {worst_free:.3f} | {_s(nominal.settle_s)} | "
              f"{nominal.torsion_pkpk_deg:.2f} / " + " / ".join(
                  f"{m.torsion_pkpk_deg:.2f}" for _, m in rob) + mark)


def swift_scan(belt, modes) -> None:
    """The swift class against its length, and at 541 taps on what the whole-step margin
    leaves (half of 720°/s²) or through the follower without its quantised tracking."""
    print("\nthe swift class (monotone, all of the acceleration, moves of 60°..180°, twist on "
          "the way ≤ 10°): 180° settle [s], α − ε2 / twist pk-pk nominal, −5 %, +5 % [deg], "
          "ticks the follower fell back")
    rows = [(f"{n} taps", n, 720, SWIFT, True) for n in ((521, 541) if quick() else
                                                           (501, 521, 541))]
    rows += [("541 taps, the nominal frequency weighted like the band's edges", 541, 720,
              Swift(nominal_weight=1.0), True),
             ("541 taps on 360°/s² (what the whole-step margin leaves)", 541, 360, SWIFT, True),
             ("541 taps, the follower counting the rounding as acceleration", 541, 720, SWIFT,
              False)]
    for label, n, a, spec, quantised in tqdm(rows, desc="swift scan", file=sys.stderr):
        shaper, worst = design_minimax(modes, 0.01, n, math.pi, Limits(180 * DEG, a * DEG),
                                       swift=spec)
        s = single(shaper, "swift")
        sc = Scenario() if quantised else Scenario(stepper_mode="follow_rounded")
        m = sweeps.settle_move(belt, s, math.pi, sc=sc)
        rob = sweeps.true_frequencies(belt, {"s": s}, [0.95, 1.05], sc=sc)["s"]
        limited = sweeps.limited_ticks(s, [(0.0, math.pi)], 8.0, sc=sc)
        print(f"  {label}: worst |I| {worst:.3f}, settles {_s(m.settle_s)}, "
              f"{m.torsion_pkpk_deg:.2f}/{m.twist_pkpk_deg:.2f}, " + ", ".join(
                  f"{r.torsion_pkpk_deg:.2f}/{r.twist_pkpk_deg:.2f}" for _, r in rob)
              + f", {limited} ticks limited")


if __name__ == "__main__":
    main()
