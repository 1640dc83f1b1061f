"""The swing a large turn leaves behind: closed forms, the model's geometry, the nonlinear
simulation, and the turn-robust shaper that meets issue 4's bar."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from flyingbelt import scenarios
from flyingbelt.model.independent import MinimalBelt
from flyingbelt.model.linear import turn_geometry
from flyingbelt.modes import ModalSet
from flyingbelt.shaping import design
from flyingbelt.shaping.turns import (
    design_for_turns,
    turn_residual,
    worst_turn_residual,
)


@pytest.mark.parametrize("move", [math.pi / 2, 2.0, math.pi])
def test_turn_residual_closed_forms(move):
    # a bare step: I± = e^{iD} − 1, so R = 2|sin(D/2)|
    assert turn_residual(np.array([1.0]), 0.01, move, 2.0) == pytest.approx(
        2 * abs(math.sin(move / 2)), rel=1e-12)
    # a ZV pair (½ at 0, ½ at π/ω): I± = −(e^{iD/2} − 1)², so R = 4 sin²(D/4) — second order
    ts, n = 1e-3, 1500
    taps = np.zeros(n + 1)
    taps[0] = taps[-1] = 0.5
    omega = math.pi / (n * ts)
    assert turn_residual(taps, ts, move, omega) == pytest.approx(
        4 * math.sin(move / 4) ** 2, rel=1e-9)


def test_small_turns_are_the_linear_theory(paper_linear):
    shaper = design(paper_linear.modal_set(), 0.01, 0.15)
    w = paper_linear.modal_set()[0].omega
    big = turn_residual(shaper.taps, 0.01, math.pi, w)
    small = turn_residual(shaper.taps, 0.01, math.radians(1.0), w)
    assert big > 0.1  # the paper's shaper leaves a third of ρ swinging after 180°
    assert small < 1e-3 * big  # a zero of H at ω_s: R = O(D²) for small moves


def test_turn_geometry_matches_the_second_derivation(paper):
    rho, r_p = turn_geometry(paper)
    belt = MinimalBelt(paper)
    rest = minimize(belt.potential, [0.01, 0.0, 0.0], method="Nelder-Mead",
                    options={"xatol": 1e-11, "fatol": 1e-15, "maxiter": 4000})
    com = belt.com(rest.x)
    assert rho == pytest.approx(math.hypot(com[0], com[1]), abs=1e-6)
    assert rho > paper.c2_m  # the tilt carries the CoM further out than c2
    assert r_p == pytest.approx(rest.x[0] + paper.r2_m, abs=1e-4)  # buckle on the x axis


@pytest.fixture(scope="module")
def ideal_runs(paper):
    sc = scenarios.Scenario(actuator="ideal", t_end_s=30.0)
    return scenarios.run(paper, sc, strategies=("constant_velocity", "polynomial", "h2",
                                                "h2_turns"))


def test_closed_form_predicts_the_simulated_swing(paper, paper_linear, ideal_runs):
    results, _ = ideal_runs
    omegas = [m.omega for m in paper_linear.modes if m.name.startswith("swing")]
    for s in ("polynomial", "h2"):
        res, m, _ = results[s]
        predicted, _ = scenarios.predicted_swing(paper, res.t, res.alpha[0], omegas)
        measured = scenarios.measured_swing(res, float(np.mean(omegas)),
                                            m.actuator_transit_s + 1.0)
        assert measured > 5e-3  # a real swing of several mm...
        assert measured == pytest.approx(predicted, rel=0.05)  # ...that the closed form predicts


def test_turn_robust_shaper_meets_issue_4(paper_linear, ideal_runs):
    results, shapers = ideal_runs
    modes = paper_linear.modal_set()
    turns = shapers["h2_turns"]
    assert worst_turn_residual(turns, [modes[0].omega], math.pi) <= 0.02
    assert turns.residual_at_modes() == pytest.approx([0.0] * len(turns.modes), abs=1e-8)
    verdict = {a.strategy: a for a in scenarios.acceptance(results, shapers)}
    assert verdict["h2_turns"].met, verdict["h2_turns"]
    # the paper's (linear) H2 design cancels the torsion mode but not the turn's swing
    h2 = results["h2"][1]
    assert not verdict["h2"].met
    assert h2.twist_pkpk_deg < 0.01 * results["constant_velocity"][1].twist_pkpk_deg
    assert h2.torsion_pkpk_deg > 100 * h2.twist_pkpk_deg


def test_turn_design_rejects_bad_input(paper_linear):
    modes = paper_linear.modal_set()
    with pytest.raises(ValueError, match="max_move_rad"):
        design_for_turns(modes, max_move_rad=float("nan"))
    with pytest.raises(ValueError, match="level"):
        design_for_turns(modes, level=0.0)
    with pytest.raises(ValueError, match="swing"):
        design_for_turns(ModalSet.from_arrays([3.7], 0.0, ["torsion"]))
    with pytest.raises(ValueError, match="turn nodes leave"):
        design_for_turns(modes, level=1e-9, max_nodes=1)


def test_turn_residual_plot_shows_the_closed_form(paper_linear):
    from flyingbelt.plots import turn_residuals

    shaper = design(paper_linear.modal_set(), 0.01, 0.15)
    w = paper_linear.modal_set()[0].omega
    ax = turn_residuals({"h2": shaper}, w, 0.03, moves_deg=[30.0, 180.0])
    x, y = ax.lines[0].get_data()
    assert list(x) == [30.0, 180.0]
    assert y[1] == pytest.approx(30.0 * turn_residual(shaper.taps, 0.01, math.pi, w))


def test_true_frequency_sweep_scales_the_belt(paper):
    out = scenarios.sweep_true_frequencies(paper, [0.9, 1.0], strategies=("h2",), t_end_s=12.0)
    (r_lo, m_lo), (r_one, m_one) = out["h2"]
    assert r_lo == pytest.approx(0.9, rel=0.01) and r_one == pytest.approx(1.0, abs=1e-12)
    # designed for the nominal belt: a 10 % slower belt is left with far more twist
    assert m_lo.twist_pkpk_deg > 20 * m_one.twist_pkpk_deg
