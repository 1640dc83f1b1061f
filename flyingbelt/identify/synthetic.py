"""Logs made by the nonlinear model, with the imperfections of real sensors — test data that
knows its own truth.

A free decay: the damped belt turns by ``move_deg`` at a constant 60°/s, then hangs free; a
sensor samples α − ε2 (torsion, as a camera over the belt sees it) and ϑ2 − ϑ2,eq (nutation)
with jitter, white noise, quantization, a slow drift, dropped samples and a gap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flyingbelt.model.linear import linearize
from flyingbelt.model.motion import ramp
from flyingbelt.model.numeric import Damping
from flyingbelt.model.simulate import simulate
from flyingbelt.params import BeltParams
from flyingbelt.units import DEG, rad2deg


@dataclass(frozen=True)
class Sensor:
    rate_hz: float = 30.0
    jitter_s: float = 0.003
    noise_deg: float = 0.05
    quantum_deg: float = 0.01
    drift_deg_s: float = 0.002
    drop_fraction: float = 0.02
    gap_s: tuple[float, float] | None = (40.0, 41.0)


def truth(params: BeltParams, xi: float) -> list[tuple[str, float, float]]:
    """(name, ω [rad/s], ξ) of the damped linear model: what identification should find."""
    return [(m.name, m.omega, m.xi) for m in linearize(params, Damping.modal(params, xi)).modes]


def decay_log(params: BeltParams, seed: int, duration_s: float = 120.0, xi: float = 0.01,
              move_deg: float = 90.0, sensor: Sensor = Sensor()):
    """(t [s], {"torsion": deg, "nutation": deg}) of a free decay after a move."""
    rng = np.random.default_rng(seed)
    move_s = move_deg / 60.0
    res = simulate(params, ramp(0.0, move_deg * DEG, 60 * DEG), move_s + duration_s + 1.0,
                   dt_out_s=0.005, damping=Damping.modal(params, xi), rtol=1e-8, atol=1e-11)
    n = int(duration_s * sensor.rate_hz)
    t = move_s + 0.5 + np.arange(n) / sensor.rate_hz + rng.normal(0, sensor.jitter_s, n)
    t = np.sort(t)
    keep = rng.random(n) >= sensor.drop_fraction
    if sensor.gap_s is not None:
        keep &= ~((t - t[0] >= sensor.gap_s[0]) & (t - t[0] < sensor.gap_s[1]))
    t = t[keep]
    out = {}
    for name, y in (("torsion", res.torsion_error), ("nutation", res.nutation_error)):
        clean = rad2deg(np.interp(t, res.t, y))
        noisy = clean + rng.normal(0, sensor.noise_deg, t.size) + sensor.drift_deg_s * (t - t[0])
        out[name] = np.round(noisy / sensor.quantum_deg) * sensor.quantum_deg
    return t - t[0], out


def period_trials(params: BeltParams, seed: int, xi: float = 0.01, trials: int = 5,
                  cycles: int = 10, reaction_sd_s: float = 0.1):
    """Stopwatch trials of the model's torsion and (merged) swing periods, with reaction-time
    errors, as (mode, cycles, seconds) rows."""
    rng = np.random.default_rng(seed)
    modes = linearize(params, Damping.modal(params, xi)).modal_set()
    rows = []
    for m in modes:
        period = 2 * np.pi / (m.omega * np.sqrt(1 - m.xi**2))
        for _ in range(trials):
            err = rng.normal(0, reaction_sd_s) - rng.normal(0, reaction_sd_s)
            rows.append((m.name, cycles, round(cycles * period + err, 2)))
    return rows
