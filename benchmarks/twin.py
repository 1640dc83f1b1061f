"""The digital twin's speed: the belt model (nonlinear, driven by the firmware's stage) on the
60 s scene, against real time, for every default strategy (median of 3), and the rest of the
pipeline once. Baseline in the same process: the linear model's forced response on the same
stage motion and grid.

Run: .venv/bin/python benchmarks/twin.py   (about 2 min here; FLYINGBELT_QUICK=1: a 20 s scene)
"""

import sys
import time
import warnings

import numpy as np
from timing import median_time
from tqdm import tqdm

from flyingbelt import load_belt, quick
from flyingbelt.model.linear import linearize
from flyingbelt.moves.deflection import participations
from flyingbelt.twin.belt import simulate_belt
from flyingbelt.twin.firmware import run_board, stage_angle
from flyingbelt.twin.run import TwinConfig, perceive
from flyingbelt.twin.strategies import DEFAULT, build
from flyingbelt.twin.targets import held_targets


def main() -> None:
    warnings.simplefilter("ignore")
    duration = 20.0 if quick() else 60.0
    runs = 1 if quick() else 3
    belt = load_belt()
    lin = linearize(belt)
    modes = lin.modal_set()
    weights = participations(lin, modes)
    cfg = TwinConfig(duration_s=duration)
    t0 = time.perf_counter()
    _, records, t, _, _, _ = perceive(cfg, progress=True)
    t_vision = time.perf_counter() - t0
    targets = held_targets(records, t, cfg.vision_delay_s)
    print(f"crowd + rendering + vision of a {duration:g} s scene ({len(records)} frames): "
          f"{t_vision:.1f} s ({len(records) / t_vision:.0f} frames/s)")
    simulate_belt(belt, np.zeros(100))  # load the generated code first
    for name in tqdm(DEFAULT, desc="strategies", file=sys.stderr):
        strategy = build(name, modes, weights=weights)
        t_fw, (motor, what) = median_time(lambda s=strategy: run_board(s, targets), runs)
        alpha = stage_angle(motor)
        t_nl, (res, _) = median_time(lambda a=alpha: simulate_belt(belt, a), runs)
        t_lin, _ = median_time(lambda r=res: lin.step(r.t, r.alpha[0]), runs)
        print(f"{name:>18} ({what}): firmware {1e3 * t_fw:6.0f} ms, belt model {t_nl:5.2f} s "
              f"(median of {runs}) = {duration / t_nl:5.1f}x faster than real time; linear "
              f"model {1e3 * t_lin:5.1f} ms -> the nonlinear one costs {t_nl / t_lin:.0f}x")
    print("target: the belt model faster than real time (ratio > 1)")


if __name__ == "__main__":
    main()
