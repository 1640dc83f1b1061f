"""The belt's deflection during a move as a matrix on the taps, against the full linear model."""

import math

import numpy as np
import pytest

from flyingbelt.modes import ModalSet, Mode
from flyingbelt.moves.deflection import deflection_matrix, participations, ramp_response
from flyingbelt.shaping import design

TS = 0.01


def test_an_undamped_mode_deflects_as_the_closed_form_of_a_one_tick_ramp():
    w = 2.6
    y = ramp_response(Mode(w, 0.0, "swing"), TS, 400)
    t = np.arange(400) * TS
    # y'' + ω²y = α'' with α a one-tick ramp: (sin ωt − sin ω(t − Ts)·[t ≥ Ts]) / (ω Ts)
    closed = (np.sin(w * t) - np.where(t >= TS, np.sin(w * (t - TS)), 0.0)) / (w * TS)
    np.testing.assert_allclose(y, closed, atol=1e-9)


def test_a_damped_mode_decays_at_its_rate():
    w, xi = 3.0, 0.05
    y = ramp_response(Mode(w, xi, "torsion"), TS, 3000)
    period = round(2 * math.pi / (w * math.sqrt(1 - xi**2)) / TS)
    peaks = [np.max(np.abs(y[k * period:(k + 1) * period])) for k in (2, 7)]
    assert peaks[1] / peaks[0] == pytest.approx(math.exp(-xi * w * 5 * period * TS), rel=0.02)


def test_the_participations_reproduce_the_linear_model_on_a_shaped_turn(paper_linear):
    modes = paper_linear.modal_set()
    c = participations(paper_linear, modes)
    assert sum(c) == pytest.approx(1.0, abs=0.01)  # a step of α is all deflection at first
    assert all(v > 0 for v in c) and c[1] > c[0]  # the torsion carries most of α − ε2
    shaper = design(modes, TS, 0.15)
    d = math.pi
    s = deflection_matrix(modes, TS, shaper.n, 10.0, c)
    t = np.arange(s.shape[0]) * TS
    alpha = d * np.cumsum(np.pad(shaper.taps, (0, t.size - shaper.n)))
    # the stage reaches each shaped sample one tick later: α(t_k) is the sum up to k − 1
    truth = paper_linear.step(t, np.concatenate([[0.0], alpha[:-1]]))["torsion_error"]
    y = d * s @ shaper.taps
    assert np.max(np.abs(y - truth)) < 0.01 * np.max(np.abs(truth))


def test_design_modes_get_the_participation_of_the_nearest_belt_mode(paper_linear):
    rounded = ModalSet((Mode(2.58, 0.01, "swing"), Mode(3.55, 0.01, "torsion")))
    exact = participations(paper_linear, paper_linear.modal_set())
    assert participations(paper_linear, rounded) == pytest.approx(exact, rel=1e-12)


def test_bad_weights_and_windows_are_refused(paper_linear):
    modes = paper_linear.modal_set()
    with pytest.raises(ValueError, match="one finite weight per mode"):
        deflection_matrix(modes, TS, 100, 5.0, (1.0,))
    with pytest.raises(ValueError, match="one finite weight per mode"):
        deflection_matrix(modes, TS, 100, 5.0, (0.5, math.nan))
    with pytest.raises(ValueError, match="shorter than the shaper"):
        deflection_matrix(modes, TS, 600, 5.0)
    with pytest.raises(ValueError, match="Ts > 0"):
        ramp_response(modes[0], 0.0, 10)
