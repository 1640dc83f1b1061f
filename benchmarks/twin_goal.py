"""The digital twin's goal on several scenes: is the board's default the quietest while the belt
tracks visitors (α − ε2 and twist, rms and peak), within 0.3 s of h2's lag? And why the gentle
class's half-way time is 2.7 s: the same class designed to be half-way by 2.6–3.0 s, with lag
traded against vibration (``--sweep``); and the variants the README weighs (``--variants``):
every strategy on belts whose frequencies are ±5 % off (designed for the nominal one), the
gentle class with a tighter nominal swing bound, with a looser residual bound off the nominal
swing frequency, with the swing's whole size bounded (what a later turn can show, not only what
the move's own end shows), at the swift class's 541 taps (5.4 s), facing newcomers sooner (a
180° move within 5° of its end by 5.0 s), and without the belt's participations.

Run: .venv/bin/python benchmarks/twin_goal.py [--seeds 0 1 ...] [--sweep] [--variants]
(about 3 min for six scenes; the sweep adds about 3 min, the variants about 10)
"""

import argparse
import math
import sys
import warnings

from tqdm import tqdm

from flyingbelt import load_belt
from flyingbelt.model.linear import linearize
from flyingbelt.moves.deflection import participations
from flyingbelt.moves.gentle import GentleSpec
from flyingbelt.moves.strategy import move_aware_gentle
from flyingbelt.twin.metrics import measure
from flyingbelt.twin.run import TwinConfig, belts_of, drive, perceive
from flyingbelt.twin.strategies import NEW, build
from flyingbelt.twin.targets import TICK_S, belt_targets

OTHERS = ("h2", "h2_turns", "move_aware", "move_aware_swift")
FIGURES = ("torsion_rms_deg", "torsion_peak_deg", "twist_rms_deg", "twist_peak_deg")
LAG_BUDGET_S = 0.3
SWIFT = "move_aware_swift"


def paper_belt():
    """The paper's belt, its modes and their participations in α − ε2."""
    params = load_belt()
    lin = linearize(params)
    modes = lin.modal_set()
    return params, modes, participations(lin, modes)


def scene(seed: int):
    """The 60 s scene's targets and ground truth for the belt under the camera."""
    cfg = TwinConfig(seed=seed)
    _, records, t, bearing, who, camera = perceive(cfg, progress=False)
    belt = belts_of(cfg)[0]
    return belt_targets(records, camera, [belt], t, cfg.vision_delay_s)[belt.id], bearing, who


def metrics(params, strategy, name, targets, bearing, who):
    _, res, _, _ = drive(params, strategy, targets)
    return measure(name, res, bearing, who)


def row(m) -> str:
    return (f"{m.torsion_rms_deg:.2f} / {m.torsion_peak_deg:.2f} | {m.twist_rms_deg:.2f} / "
            f"{m.twist_peak_deg:.2f} | {m.nutation_rms_deg:.3f} | {m.lag_s:.2f} | "
            f"{m.turn_latency_s:.2f}")


def variants(params, modes, weights, strategies, data) -> None:
    """Belts ±5 % off, and the gentle class's variants the README weighs (one scene)."""
    print("\nvariants (the first seed): α − ε2 rms / peak | twist rms / peak | nutation rms | lag "
          "| turn latency")
    for f in (0.95, 1.05):
        belt = params.replace(cable_lengths_m=tuple(c / f**2 for c in params.cable_lengths_m))
        for n, s in strategies.items():
            print(f"  true frequencies ×{f:g}, {n:>18} | {row(metrics(belt, s, n, *data))}")
    others = {"eps_nominal 0.05": dict(weights=weights, spec=GentleSpec(eps_nominal=0.05)),
              "residual 1.2° off ω_s": dict(weights=weights,
                                            spec=GentleSpec(residual_off_rad=math.radians(1.2))),
              "swing's size ≤ 0.8° in any orientation": dict(
                  weights=weights, spec=GentleSpec(residual_any_orientation=True)),
              "541 taps (5.4 s)": dict(weights=weights, spec=GentleSpec(n_taps=541)),
              "within 5° of 180° by 5.0 s": dict(weights=weights, spec=GentleSpec(facing_s=5.0)),
              "every mode alike": dict(weights=None)}
    for label, kw in tqdm(others.items(), desc="variants", file=sys.stderr):
        s = move_aware_gentle(modes, **kw)
        print(f"  {NEW}, {label} | {row(metrics(params, s, label, *data))}")


HEADER = ("strategy | α − ε2 rms / peak [°] | twist rms / peak [°] | nutation rms [°] | lag [s] "
          "| turn latency [s]")


def scene_rows(params, strategies: dict, seed: int) -> dict:
    """Every strategy's twin figures on the scene ``seed``, printed a row each."""
    data = scene(seed)
    rows = {n: metrics(params, s, n, *data) for n, s in strategies.items()}
    print(f"seed {seed}:")
    for n, m in rows.items():
        print(f"  {n:>18} | {row(m)}")
    return rows


def verdict(rows: dict, name: str = NEW) -> str:
    """Is ``name`` the quietest of them all on each figure, within the lag budget of h2's?"""
    new, h2 = rows[name], rows["h2"]
    rivals = [o for o in rows if o != name]
    best = [f for f in FIGURES if all(getattr(new, f) <= getattr(rows[o], f) for o in rivals)]
    lag = new.lag_s - h2.lag_s
    within = round(lag / TICK_S) <= round(LAG_BUDGET_S / TICK_S)  # lags are whole ticks
    return (f"{name} best on {len(best)} of 4 ({', '.join(best) or 'none'}); lag {lag:+.2f} s "
            f"against h2 ({'within' if within else 'over'} {LAG_BUDGET_S} s)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4, 5])
    ap.add_argument("--sweep", action="store_true", help="the gentle class's half-way time")
    ap.add_argument("--variants", action="store_true", help="belts ±5 %% off, other designs")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    params, modes, weights = paper_belt()
    strategies = {n: build(n, modes, weights=weights) for n in (*OTHERS, NEW)}
    print(HEADER)
    for seed in tqdm(args.seeds, desc="scenes", file=sys.stderr):
        rows = scene_rows(params, strategies, seed)
        print(f"  {verdict(rows)}")
        print(f"  {verdict(rows, SWIFT)}")
    first = scene(args.seeds[0]) if args.sweep or args.variants else None
    if args.variants:
        variants(params, modes, weights, strategies, first)
    if args.sweep:
        print(f"\nthe gentle class half-way by T (seed {args.seeds[0]}): T [s] | α − ε2 rms / "
              "peak | twist rms / peak | nutation rms | lag [s] | turn latency [s]")
        for half in tqdm((2.6, 2.7, 2.8, 3.0), desc="half-way times", file=sys.stderr):
            s = move_aware_gentle(modes, weights=weights, spec=GentleSpec(half_s=half))
            print(f"  {half:.1f} | {row(metrics(params, s, f'half {half}', *first))}")


if __name__ == "__main__":
    main()
