"""How often the identification's 95 % intervals cover the truth, on exact damped sinusoids
(2.57 and 3.73 rad/s) with noise and uneven sampling, over 200 records of 60 s.
Run: .venv/bin/python benchmarks/identify_coverage.py
"""

import math
import warnings

import numpy as np

from flyingbelt.identify.logs import TimeSeries
from flyingbelt.identify.series import identify_signal

MODES = [(2.57, 0.01, 0.1), (3.73, 0.008, 0.12)]


def main(records: int = 200) -> None:
    rng = np.random.default_rng(5)
    hits_w = hits_x = n = 0
    err_w = []
    for _ in range(records):
        t = np.sort(rng.uniform(0, 60, 1800))
        y = rng.normal(0, 0.003, t.size)
        for w, z, a in MODES:
            y += a * np.exp(-z * w * t) * np.cos(w * math.sqrt(1 - z * z) * t
                                                  + rng.uniform(0, 2 * np.pi))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = identify_signal(TimeSeries(t, {"y": y}), "y", max_modes=2)
        for m, (w, z, _) in zip(sorted(r.modes, key=lambda m: m.omega), MODES, strict=True):
            hits_w += m.omega_ci[0] <= w <= m.omega_ci[1]
            hits_x += m.xi_ci[0] <= z <= m.xi_ci[1]
            err_w.append(abs(m.omega / w - 1))
            n += 1
    print(f"95 % intervals cover the truth: omega {100 * hits_w / n:.1f} %, "
          f"xi {100 * hits_x / n:.1f} % of {n} estimates; "
          f"median |omega error| {100 * np.median(err_w):.4f} %")


if __name__ == "__main__":
    main()
