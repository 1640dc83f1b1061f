"""The paper's point-to-point comparison (§VI, Table 2) on the nonlinear model, and metrics.

Four ways to turn the belt by 180°: constant velocity (60°/s, 3 s), a jerk-limited S-curve
(ruckig: 60°/s, 45°/s², 45°/s³ — 5.33 s, the paper's 5.3 s), the time-optimal shaper and the
H2 shaper-smoother (s_f = 0.15), each reference followed by the stepper model (180°/s, 720°/s²,
10 000 steps/rev; the firmware's follower, or ``stepper_mode="chase"`` for AccelStepper's
``moveTo``; ``actuator="ideal"`` gives the paper's ideal joint instead).

Beyond the paper, ``h2_turns`` is the turn-robust H2 shaper (``flyingbelt.shaping.turns``): the
same design with extra zero-vibration conditions below the swing mode, placed so that a turn of
up to 180° leaves (almost) no swing — the nonlinear effect that dominates α − ε2 here.

Metrics (degrees), over the **residual window**: from the actuator's transit time (α within
0.01° of its final value for good) to the end of the run — the paper's figures for the shaped
moves are only possible after the move. Belt transit time: when α − ε2 and ϑ2 − ϑ2,eq both stay
within 0.5° for the rest of the run ("> 60 s" if they never do).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from flyingbelt.model.linear import linearize, turn_geometry
from flyingbelt.model.motion import sampled
from flyingbelt.model.numeric import Damping
from flyingbelt.model.simulate import SimResult, simulate
from flyingbelt.modes import ModalSet
from flyingbelt.params import BeltParams
from flyingbelt.planning import constant_velocity, s_curve, shaped_reference, stepper
from flyingbelt.shaping import Shaper, design, design_time_optimal
from flyingbelt.shaping.turns import design_for_turns, has_swing, turn_residual_path
from flyingbelt.units import DEG, rad2deg

STRATEGIES = ("constant_velocity", "polynomial", "time_optimal", "h2")
BEYOND = ("h2_turns",)  # not in the paper
SHAPED = ("time_optimal", "h2", "h2_turns")
COLUMNS = ("torsion_pkpk_deg", "torsion_rms_deg", "nutation_pkpk_deg", "nutation_rms_deg",
           "actuator_transit_s", "belt_transit_s")
#: The paper's Table 2, for the table's side-by-side columns.
PAPER = {
    "constant_velocity": (57.2, 20.1, 1.52, 0.57, 3.0, math.inf),
    "polynomial": (5.07, 1.77, 0.688, 0.241, 5.3, math.inf),
    "time_optimal": (1.56, 0.54, 0.988, 0.336, 4.6, 4.6),
    "h2": (0.0941, 0.0484, 0.869, 0.304, 5.4, 5.4),
}


@dataclass(frozen=True)
class Scenario:
    """The PTP scenario's choices (SI units, radians)."""

    move_rad: float = math.pi
    t_end_s: float = 60.0
    cv_rate: float = 60 * DEG
    s_curve_limits: tuple[float, float, float] = (60 * DEG, 45 * DEG, 45 * DEG)
    s_f: float = 0.15
    ts_s: float = 0.01
    actuator: str = "stepper"  # or "ideal"
    stepper_limits: tuple[float, float] = (180 * DEG, 720 * DEG)
    stepper_mode: str = "follow"  # the firmware's follower; "chase": AccelStepper's moveTo
    settle_rad: float = 0.5 * DEG
    turn_level: float = 0.02  # h2_turns: worst swing per metre of CoM offset, moves ≤ move_rad


@dataclass(frozen=True)
class Metrics:
    strategy: str
    torsion_pkpk_deg: float
    torsion_rms_deg: float
    nutation_pkpk_deg: float
    nutation_rms_deg: float
    actuator_transit_s: float
    belt_transit_s: float
    twist_pkpk_deg: float  # beyond the paper: the belt's own yaw relative to the rotor


def pkpk(y: np.ndarray) -> float:
    return float(np.ptp(y)) if y.size else float("nan")


def rms(y: np.ndarray) -> float:
    """Root mean square about the mean (the oscillation's rms)."""
    return float(np.sqrt(np.mean((y - np.mean(y)) ** 2))) if y.size else float("nan")


def settle_time(t: np.ndarray, y: np.ndarray, tol: float) -> float:
    """First time after which |y| ≤ tol for good; ∞ if the last sample is outside."""
    outside = np.flatnonzero(np.abs(y) > tol)
    if outside.size == 0:
        return float(t[0])
    if outside[-1] == len(t) - 1:
        return math.inf
    return float(t[outside[-1] + 1])


def metrics(strategy: str, res: SimResult, settle_rad: float = 0.5 * DEG) -> Metrics:
    alpha = res.alpha[0]
    act = settle_time(res.t, alpha - alpha[-1], 0.01 * DEG)
    win = res.t >= act
    torsion = res.torsion_error - (res.torsion_error[0])  # about its value at rest
    nut = res.nutation_error
    belt = max(settle_time(res.t, torsion, settle_rad), settle_time(res.t, nut, settle_rad))
    twist = np.unwrap(res.x[:, 3]) - alpha
    return Metrics(strategy, rad2deg(pkpk(torsion[win])), rad2deg(rms(torsion[win])),
                   rad2deg(pkpk(nut[win])), rad2deg(rms(nut[win])), act, belt,
                   rad2deg(pkpk(twist[win])))


def shapers_for(modes: ModalSet, sc: Scenario, turns: bool = True) -> dict[str, Shaper]:
    """The scenario's shapers; ``h2_turns`` only with ``turns`` and a mode named "swing"."""
    out = {"time_optimal": design_time_optimal(modes, sc.ts_s),
           "h2": design(modes, sc.ts_s, sc.s_f)}
    if turns and has_swing(modes):
        out["h2_turns"] = design_for_turns(modes, sc.ts_s, sc.s_f, abs(sc.move_rad),
                                           sc.turn_level)
    return out


def motion_for(strategy: str, sc: Scenario, shapers: dict[str, Shaper]):
    """The rotor motion of one strategy, and the stepper's report (None if ideal)."""
    if strategy == "constant_velocity":
        ideal = constant_velocity(sc.move_rad, sc.cv_rate)
    elif strategy == "polynomial":
        ideal, _ = s_curve(sc.move_rad, *sc.s_curve_limits)
    else:
        t, ref = shaped_reference(shapers[strategy], sc.move_rad, sc.t_end_s)
        ideal = sampled(t, ref, kind="linear")
    if sc.actuator == "ideal":
        return ideal, None
    t = np.arange(0.0, sc.t_end_s + sc.ts_s / 2, sc.ts_s)  # the firmware's 100 Hz samples
    rest = np.where(t > 0, sc.move_rad, 0.0)  # the limiter's output: where the move ends
    return stepper(t, ideal(t)[0], *sc.stepper_limits, mode=sc.stepper_mode, rest_rad=rest)


def run(params: BeltParams, sc: Scenario = Scenario(), modes: ModalSet | None = None,
        damping: Damping | None = None, strategies=STRATEGIES + BEYOND, progress=None):
    """Simulate every strategy; returns {strategy: (SimResult, Metrics, report)} and shapers.
    Strategies whose shaper cannot be made (``h2_turns`` without a swing mode) are skipped."""
    modes = modes if modes is not None else linearize(params).modal_set()
    shapers = shapers_for(modes, sc, turns="h2_turns" in strategies)
    out = {}
    for s in strategies:
        if s in SHAPED and s not in shapers:
            continue
        motion, report = motion_for(s, sc, shapers)
        res = simulate(params, motion, sc.t_end_s, damping=damping, rtol=1e-8, atol=1e-11)
        out[s] = (res, metrics(s, res, sc.settle_rad), report)
        if progress is not None:
            progress.update(1)
    return out, shapers


def _fmt(v: float, digits: int = 3) -> str:
    return "> 60" if math.isinf(v) else f"{v:.{digits}g}"


def table_markdown(results: dict) -> str:
    head = ("| strategy | torsion pk-pk [°] (paper) | torsion rms [°] (paper) | nutation pk-pk [°] "
            "(paper) | nutation rms [°] (paper) | actuator transit [s] (paper) | belt transit "
            "[s] (paper) | belt twist pk-pk [°] |")
    lines = [head, "|" + " --- |" * 8]
    for s, (_, m, _) in results.items():
        ours = [getattr(m, c) for c in COLUMNS]
        theirs = [_fmt(p) for p in PAPER[s]] if s in PAPER else ["—"] * len(COLUMNS)
        cells = [f"{_fmt(o)} ({p})" for o, p in zip(ours, theirs, strict=True)]
        lines.append(f"| {s} | " + " | ".join(cells) + f" | {_fmt(m.twist_pkpk_deg)} |")
    return "\n".join(lines) + "\n"


def table_csv(results: dict, strategies=STRATEGIES, columns=COLUMNS) -> str:
    """The table as CSV: the paper's four strategies and columns unless told otherwise."""
    lines = ["strategy," + ",".join(columns)]
    for s, (_, m, _) in results.items():
        if s not in strategies:
            continue
        d = asdict(m)
        lines.append(s + "," + ",".join(
            "inf" if math.isinf(d[c]) else f"{d[c]:.6g}" for c in columns))
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Acceptance:
    """One shaped strategy against the acceptance bar: residual torsion pk-pk ≥ ``factor``× below
    constant velocity, and the belt settled (0.5°) ≤ 0.5 s after the shaper's last tap."""

    strategy: str
    ratio: float
    settle_after_shaper_s: float
    factor: float = 100.0

    @property
    def met(self) -> bool:
        return self.ratio >= self.factor and self.settle_after_shaper_s <= 0.5


def acceptance(results: dict, shapers: dict[str, Shaper]) -> list[Acceptance]:
    cv = results["constant_velocity"][1].torsion_pkpk_deg
    out = []
    for s in SHAPED:
        if s in results and s in shapers:
            m = results[s][1]
            out.append(Acceptance(s, cv / m.torsion_pkpk_deg,
                                  m.belt_transit_s - shapers[s].duration_s))
    return out


def predicted_swing(params: BeltParams, t_s: np.ndarray, alpha_rad: np.ndarray,
                    omegas) -> tuple[float, float]:
    """(swing [m], ε2 [rad]) amplitudes the closed form of ``shaping.turns`` predicts for the
    rotor path: ρ·R and ρ·R / r_P, the worst over the swing ``omegas``."""
    rho, r_p = turn_geometry(params)
    r = max(turn_residual_path(t_s, alpha_rad, w) for w in omegas)
    return rho * r, rho * r / r_p


def measured_swing(res: SimResult, omega_rad_s: float, t_from_s: float) -> float:
    """The simulated swing's amplitude [m] after ``t_from_s``: the semi-major axis |A| + |B| of
    the centre's path fitted as A e^{iωt} + B e^{−iωt} about its mean."""
    win = res.t >= t_from_s
    z = res.x[win, 0] + 1j * res.x[win, 1]
    t = res.t[win]
    basis = np.column_stack([np.exp(1j * omega_rad_s * t), np.exp(-1j * omega_rad_s * t)])
    coef = np.linalg.lstsq(basis, z - z.mean(), rcond=None)[0]
    return float(np.sum(np.abs(coef)))


# ---------------------------------------------------------------------------------------
# Beyond the paper's table: sweeps
# ---------------------------------------------------------------------------------------

def residual_after(params: BeltParams, strategy: str, sc: Scenario, shapers: dict,
                   t_end_s: float) -> Metrics:
    """One strategy's metrics on a shortened run (for sweeps)."""
    sc = Scenario(**{**asdict(sc), "t_end_s": t_end_s})
    motion, _ = motion_for(strategy, sc, shapers)
    res = simulate(params, motion, t_end_s, rtol=1e-7, atol=1e-10)
    return metrics(strategy, res, sc.settle_rad)


def sweep_move_length(params: BeltParams, moves_deg,
                      strategies=("polynomial", "h2", "h2_turns"),
                      modes: ModalSet | None = None, t_end_s: float = 25.0,
                      actuator: str = "ideal") -> dict[str, list[Metrics]]:
    """Residual vibration against move length: the S-curve's depends erratically on it (its
    acceleration phases must happen to match the belt's period), the shaper's does not."""
    modes = modes if modes is not None else linearize(params).modal_set()
    base = Scenario(actuator=actuator)
    shapers = shapers_for(modes, base, turns="h2_turns" in strategies)
    return {s: [residual_after(params, s, Scenario(**{**asdict(base), "move_rad": m * DEG}),
                               shapers, t_end_s) for m in moves_deg] for s in strategies}


def sweep_mistuning(params: BeltParams, factors, move_deg: float = 180.0,
                    t_end_s: float = 25.0, actuator: str = "ideal", strategy: str = "h2"
                    ) -> list[Metrics]:
    """The ``strategy``'s shaper designed for the model's modes × ``factor`` (a mistuned
    identification), on the true belt."""
    modes = linearize(params).modal_set()
    sc = Scenario(actuator=actuator, move_rad=move_deg * DEG)
    out = []
    for f in factors:
        wrong = ModalSet(tuple(type(m)(m.omega * f, m.xi, m.name) for m in modes))
        shapers = shapers_for(wrong, sc, turns=strategy == "h2_turns")
        out.append(residual_after(params, strategy, sc, shapers, t_end_s))
    return out


def sweep_smoothing(params: BeltParams, s_fs, t_end_s: float = 25.0, actuator: str = "ideal"
                    ) -> list[tuple[float, float, Metrics]]:
    """(s_f, shaper duration [s], metrics) — the trade-off between delay and residual motion."""
    modes = linearize(params).modal_set()
    out = []
    for s_f in s_fs:
        sc = Scenario(actuator=actuator, s_f=s_f)
        shapers = shapers_for(modes, sc, turns=False)
        out.append((s_f, shapers["h2"].duration_s,
                    residual_after(params, "h2", sc, shapers, t_end_s)))
    return out


def sweep_stepper_accel(params: BeltParams, accels_rad_s2, strategies=("h2", "h2_turns"),
                        modes_of_stepper=("follow", "chase"), t_end_s: float = 30.0
                        ) -> dict[tuple[str, str], list[Metrics]]:
    """The shaped moves through the stepper model at several acceleration limits, for the
    firmware's follower and for AccelStepper's chase ({(strategy, mode): metrics}). The chase
    lags a moving target by about v²/(2a), a distortion that re-excites the belt (falling as
    1/a); the follower tracks exactly where the limits allow."""
    modes = linearize(params).modal_set()
    base = Scenario()
    shapers = shapers_for(modes, base, turns="h2_turns" in strategies)
    out: dict[tuple[str, str], list[Metrics]] = {}
    for mode in modes_of_stepper:
        for a in accels_rad_s2:
            sc = Scenario(stepper_limits=(base.stepper_limits[0], float(a)), stepper_mode=mode)
            for s in strategies:
                out.setdefault((s, mode), []).append(
                    residual_after(params, s, sc, shapers, t_end_s))
    return out


def sweep_true_frequencies(params: BeltParams, factors, strategies=("polynomial", "h2",
                                                                    "h2_turns"),
                           t_end_s: float = 25.0, actuator: str = "ideal"
                           ) -> dict[str, list[tuple[float, Metrics]]]:
    """Every strategy planned for ``params`` and run on belts whose frequencies are off by
    ``factor``: cables of l/factor² (both the swing and the torsion scale as 1/√l). Returns
    {strategy: [(the true belt's torsion frequency / the design's, metrics)]}."""
    modes = linearize(params).modal_set()
    sc = Scenario(actuator=actuator, t_end_s=t_end_s)
    shapers = shapers_for(modes, sc, turns="h2_turns" in strategies)
    torsion = modes[-1].omega
    out: dict[str, list[tuple[float, Metrics]]] = {s: [] for s in strategies}
    for f in factors:
        belt = params.replace(cable_lengths_m=tuple(lc / f**2 for lc in params.cable_lengths_m))
        ratio = linearize(belt).modal_set()[-1].omega / torsion
        for s in strategies:
            out[s].append((ratio, residual_after(belt, s, sc, shapers, t_end_s)))
    return out
