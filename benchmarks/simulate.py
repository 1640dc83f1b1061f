"""Wall time of the paper's 60 s scenario (180° at 60°/s, undamped, rtol 1e-9), median of 5.

Baseline in the same process: the linear model's forced response on the same time grid.
Run: .venv/bin/python benchmarks/simulate.py
"""

import numpy as np
from timing import median_time

from flyingbelt import load_belt
from flyingbelt.model.linear import linearize
from flyingbelt.model.motion import ramp
from flyingbelt.model.simulate import simulate
from flyingbelt.units import DEG


def main() -> None:
    belt = load_belt()
    motion = ramp(0.0, np.pi, 60 * DEG)
    simulate(belt, motion, 1.0)  # compile / load the generated code first
    lin = linearize(belt)
    t_nl, res = median_time(lambda: simulate(belt, motion, 60.0, rtol=1e-9))
    t_lin, _ = median_time(lambda: lin.step(res.t, res.alpha[0]))
    after = res.t >= 3.0
    e = res.energy_J[after]
    print(f"nonlinear 60 s scenario, rtol 1e-9: {t_nl:.3f} s (median of 5), "
          f"{res.nfev} rhs evaluations, {1e6 * t_nl / res.nfev:.1f} us each")
    print(f"linear forced_response on the same grid: {t_lin:.4f} s -> ratio {t_nl / t_lin:.1f}x")
    print(f"max cable-length residual: {np.max(np.abs(res.cable_residual_m)):.2e} m")
    print(f"energy drift after the move: {np.ptp(e) / e[0]:.2e} (relative)")
    print("target: <= 1 s")


if __name__ == "__main__":
    main()
