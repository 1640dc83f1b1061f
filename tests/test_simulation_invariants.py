"""The nonlinear simulation: constraints, energy, statics, impulses, and the linear limit."""

import warnings

import numpy as np
import pytest

from flyingbelt.model.motion import CallableMotion, hold, ramp, sampled
from flyingbelt.model.numeric import Damping
from flyingbelt.model.simulate import SlackCableWarning, simulate
from flyingbelt.units import DEG


@pytest.fixture(scope="module")
def cv_move(paper):
    """The paper's scenario: 180° at 60°/s, undamped, 60 s, rtol 1e-9."""
    return simulate(paper, ramp(0.0, np.pi, 60 * DEG), 60.0)


def test_cable_lengths_hold(cv_move):
    assert np.max(np.abs(cv_move.cable_residual_m)) <= 1e-9


def test_energy_is_conserved_after_the_move(cv_move):
    after = cv_move.t >= 3.0
    e = cv_move.energy_J[after]
    assert e[0] > 1e-4  # the move did leave the belt swinging
    assert np.ptp(e) / e[0] <= 1e-8


def test_energy_changes_during_the_move(cv_move):
    during = (cv_move.t > 0.05) & (cv_move.t < 2.95)
    assert np.ptp(cv_move.energy_J[during]) > 1e-3 * cv_move.energy_J[-1]


def test_belt_follows_and_oscillates(cv_move):
    end = cv_move.t >= 3.0
    # about α = π, the belt oscillates (no damping) but its mean follows the rotor
    assert abs(np.mean(cv_move.epsilon2[end]) - np.pi) < 2 * DEG
    assert np.ptp(cv_move.torsion_error[end]) > 10 * DEG


def test_tensions_at_rest_carry_the_weight(paper):
    r = simulate(paper, hold(0.3), 2.0)
    # static: the vertical components of the three tensions carry m g; nothing moves
    np.testing.assert_allclose(r.epsilon2, r.epsilon2[0], atol=1e-10)
    T = r.tensions_N[:, 0]
    assert np.all(T > 0)
    # each cable's vertical share: T_k · h_k / l_k with h_k from the equilibrium geometry
    from flyingbelt.model.linear import equilibrium
    eq = equilibrium(paper)
    np.testing.assert_allclose(T, eq.tensions_N, rtol=1e-9)
    assert np.sum(T) * paper.drop_m / 1.5 == pytest.approx(paper.m2_kg * 9.81, rel=1e-3)


def test_impulse_at_velocity_jump_conserves_cables(paper):
    # a velocity step at t = 0.5 s: the projection keeps ċ = 0, so no drift follows it
    m = CallableMotion(lambda t: 0.5 * max(t - 0.5, 0.0), lambda t: 0.5 * (t >= 0.5),
                       lambda t: 0.0, jumps=(0.5,))
    r = simulate(paper, m, 3.0)
    assert np.max(np.abs(r.cable_residual_m)) < 1e-10
    assert np.ptp(r.torsion_error[r.t > 0.6]) > 0.1 * DEG


@pytest.mark.parametrize("kappa_deg", [0.0, 40.0])
def test_small_moves_agree_with_linear_model(paper, kappa_deg):
    from flyingbelt.model.linear import linearize

    belt = paper.replace(kappa_rad=kappa_deg * DEG)
    lin = linearize(belt)
    a = 1.0 * DEG  # the "small move (≤ 1°)"; the difference grows as a²
    r = simulate(belt, ramp(0.0, a, a / 3.0), 20.0)
    y = lin.step(r.t, r.alpha[0])
    for name, nl in (("epsilon2", r.epsilon2 - lin.eq.epsilon2),
                     ("torsion_error", r.torsion_error - (0 - lin.eq.epsilon2))):
        err = np.max(np.abs(nl - y[name])) / np.max(np.abs(y[name]))
        assert err <= 1e-4, name


def test_linear_nutation_is_the_odd_part_of_the_nonlinear(paper):
    # κ = 40°: the buckle is off the cables' mirror plane and α → ϑ2 has a first-order gain.
    # The nonlinear nutation also has a second-order part (even in the move): half the
    # difference of a move and its mirror, ±1°, keeps the odd part, which the linear model is.
    from flyingbelt.model.linear import linearize

    belt = paper.replace(kappa_rad=40 * DEG)
    lin = linearize(belt)
    a = 1.0 * DEG
    up, down = (simulate(belt, ramp(0.0, s * a, a / 3.0), 20.0) for s in (1, -1))
    np.testing.assert_array_equal(up.t, down.t)
    y = lin.step(up.t, up.alpha[0])["theta2"]
    odd = (up.theta2 - down.theta2) / 2
    assert np.max(np.abs(y)) > 1e-6  # a gain to check
    assert np.max(np.abs(odd - y)) <= 1e-3 * np.max(np.abs(y))


def test_nutation_is_second_order_for_a_mirror_symmetric_belt(paper, paper_linear):
    # κ = 0: α is odd under the mirror y → −y, the tilt magnitude even: the linear gain from α
    # to ϑ2 vanishes and the nutation grows as the move squared (the paper's "centrifugal" cause)
    assert np.max(np.abs(paper_linear.frf(np.linspace(1, 5, 50), "theta2"))) < 1e-9
    peaks = []
    for a in (0.4 * DEG, 0.2 * DEG):
        r = simulate(paper, ramp(0.0, a, a / 3.0), 10.0, rtol=1e-11, atol=1e-14)
        peaks.append(np.ptp(r.nutation_error))
    assert peaks[0] / peaks[1] == pytest.approx(4.0, rel=0.1)


def test_damping_gives_the_linear_models_damping_ratios(paper):
    # the nonlinear simulation's drag, read back from its free decay by the damped-sinusoid fit
    # (the identification's, independent of the model), against the linear model's modal
    # damping (from D_r) and the nominal ξ = 0.02 that Damping.modal aims at
    from flyingbelt.identify.logs import TimeSeries
    from flyingbelt.identify.series import identify_signal
    from flyingbelt.model.linear import linearize

    damping = Damping.modal(paper, 0.02)
    r = simulate(paper, ramp(0.0, np.pi / 2, 60 * DEG), 30.0, damping=damping)
    free = r.t > 3.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        fit = identify_signal(TimeSeries(r.t[free], {"y": r.torsion_error[free]}), "y",
                              max_modes=3)
    lin = linearize(paper, damping)
    assert len(fit.modes) == 2  # the swing pair (0.06 % apart) and the torsion
    for m in fit.modes:
        near = [x for x in lin.modes if abs(x.omega - m.omega) < 0.01 * m.omega]
        assert near, m.omega
        assert m.xi == pytest.approx(np.mean([x.xi for x in near]), rel=0.02)
        assert m.xi == pytest.approx(0.02, rel=0.03)
    e = r.energy_J
    assert np.all(np.diff(e[free]) <= 1e-12 * e[free][0])  # drag only takes energy away


def test_slack_cable_warns_with_time_and_cable(paper):
    from flyingbelt.model.linear import equilibrium

    # a hard sideways kick (5 m/s): the belt flies up and a cable goes slack
    x0 = np.concatenate([equilibrium(paper).q, [0, 5.0, 0, 0, 0, 0]])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = simulate(paper, hold(), 1.0, x0=x0, rtol=1e-8, atol=1e-11)
        quiet = len(w)
        simulate(paper, hold(), 1.0)
    msgs = [str(x.message) for x in w if issubclass(x.category, SlackCableWarning)]
    assert quiet == len(w) >= 1  # the belt at rest raised nothing
    # each message names a cable whose tension went ≤ 0, and the first time it did
    for msg in msgs:
        words = msg.split()
        assert words[0] == "cable" and words[2:5] == ["slack", "at", "t"]
        k = "ABC".index(words[1])
        first = r.t[np.flatnonzero(r.tensions_N[k] <= 0)[0]]
        assert float(words[6]) == pytest.approx(first, abs=5e-4)


def test_bad_inputs(paper):
    with pytest.raises(ValueError, match="t_end_s"):
        simulate(paper, hold(), -1.0)
    with pytest.raises(ValueError, match="finite"):
        sampled([0, 1, 2], [0, float("nan"), 1])
    with pytest.raises(ValueError, match="increasing"):
        sampled([0, 2, 1], [0, 1, 1])
    with pytest.raises(ValueError, match="rate"):
        ramp(0, 1, 0)
