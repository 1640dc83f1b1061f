"""Time-series identification: accuracy on nonlinear-model logs, interval coverage on signals
with a known truth, verdicts, and bad logs."""

import math
import tomllib
import warnings

import numpy as np
import pytest

from flyingbelt.identify import IdentificationWarning, LogError, identify_log
from flyingbelt.identify.logs import TimeSeries, write_time_series
from flyingbelt.identify.series import identify_signal
from flyingbelt.identify.synthetic import decay_log, truth
from flyingbelt.units import deg2rad


def quiet(f, *a, **k):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)
        return f(*a, **k)


# the model logs' largest ω error is the 9° torsion's −0.11 % (its amplitude-dependent
# frequency); ξ within 25 %
def check_against_truth(modes, true_modes, w_rel=0.0012, xi_rel=0.25):
    for m in modes:
        name, w, xi = min(true_modes, key=lambda tm: abs(tm[1] - m.omega))
        assert m.omega == pytest.approx(w, rel=w_rel), name
        assert m.xi == pytest.approx(xi, rel=xi_rel), name


def test_committed_log_recovers_the_model_modes():
    ident = quiet(identify_log, "data/logs/decay_paper.csv")
    with open("data/logs/truth.toml", "rb") as f:
        true_modes = [(m["name"], m["omega_rad_s"], m["xi"]) for m in tomllib.load(f)["mode"]]
    assert len(ident.modes) == 2  # the two swings cannot be told apart in 120 s; one torsion
    check_against_truth(ident.modes, true_modes)


@pytest.mark.parametrize(("seed", "xi"), [(11, 0.005), (12, 0.02)])
def test_fresh_model_logs_of_60_s(paper, seed, xi):
    t, sig = decay_log(paper, seed, duration_s=60.0, xi=xi)
    ts = TimeSeries(t, {k: deg2rad(v) for k, v in sig.items()}, "model")
    r = quiet(identify_signal, ts, "torsion")
    assert len(r.modes) == 2
    check_against_truth(r.modes, truth(paper, xi))


def damped_sum(rng, t, modes, noise_rad):
    y = np.zeros_like(t)
    for w, z, a in modes:
        wd = w * math.sqrt(1 - z * z)
        y += a * np.exp(-z * w * t) * np.cos(wd * t + rng.uniform(0, 2 * np.pi))
    return y + rng.normal(0, noise_rad, t.size)


def test_intervals_cover_the_truth_at_their_rate():
    rng = np.random.default_rng(5)
    modes = [(2.57, 0.01, 0.1), (3.73, 0.008, 0.12)]
    err_w, err_x, half_w, half_x = [], [], [], []
    for _ in range(60):
        t = np.sort(rng.uniform(0, 60, 1800))
        ts = TimeSeries(t, {"y": damped_sum(rng, t, modes, 0.003)})
        r = quiet(identify_signal, ts, "y", max_modes=2)
        for m, (w, z, _) in zip(sorted(r.modes, key=lambda m: m.omega), modes, strict=True):
            err_w.append(m.omega - w)
            err_x.append(m.xi - z)
            half_w.append((m.omega_ci[1] - m.omega_ci[0]) / 2)
            half_x.append((m.xi_ci[1] - m.xi_ci[0]) / 2)
    for err, half in ((err_w, half_w), (err_x, half_x)):
        err, half = np.abs(err), np.array(half)
        rate = np.mean(err <= half)
        assert 0.88 <= rate <= 0.99, rate  # 95 % intervals, 120 of them
        # and they are as wide as the spread of the errors says, not wider: a 95 % half-width
        # is 1.96 standard errors (an interval that covers everything would fail here)
        ratio = np.median(half) / (1.96 * np.sqrt(np.mean(err**2)))
        assert 0.7 <= ratio <= 1.4, ratio


@pytest.mark.parametrize("seed", [0, 1, 3, 4, 5])
def test_exact_damped_sinusoids_give_their_frequency(seed):
    # two modes of known ω, ξ on uneven samples: without noise the fit is exact; with noise,
    # within its own standard error and far inside the 0.11 % of the model logs
    rng = np.random.default_rng(seed)
    modes = [(rng.uniform(2.0, 3.0), rng.uniform(0.003, 0.02), 0.1),
             (rng.uniform(3.5, 5.0), rng.uniform(0.003, 0.02), 0.08)]
    t = np.sort(rng.uniform(0, 60, 1800))
    clean = damped_sum(rng, t, modes, 0.0)
    for noise, rel, xi_rel in ((0.0, 1e-7, 1e-5), (0.003, 3e-4, 0.05)):
        y = clean + rng.normal(0, noise, t.size)
        r = quiet(identify_signal, TimeSeries(t, {"y": y}), "y", max_modes=2)
        assert len(r.modes) == 2
        for m, (w, z, _) in zip(sorted(r.modes, key=lambda m: m.omega), modes, strict=True):
            assert m.omega == pytest.approx(w, rel=rel)
            assert abs(m.omega - w) <= 4 * m.omega_sd + 1e-9 * w
            assert m.xi == pytest.approx(z, rel=xi_rel)


def _series(tmp_path, t, y_deg, name="s.csv"):
    f = tmp_path / name
    write_time_series(f, t, {"torsion": y_deg})
    return f


def test_verdicts_name_what_is_unreliable(tmp_path):
    rng = np.random.default_rng(3)
    t = np.arange(0, 8, 1 / 30)
    short = np.degrees(damped_sum(rng, t, [(3.7, 0.01, 0.1)], 1e-3))
    with pytest.warns(IdentificationWarning, match="too short"):
        identify_log(_series(tmp_path, t, short))
    t = np.arange(0, 60, 1 / 30)
    clipped = np.clip(np.degrees(damped_sum(rng, t, [(3.7, 0.005, 0.2)], 1e-3)), -8, 8)
    with pytest.warns(IdentificationWarning, match="clipping"):
        identify_log(_series(tmp_path, t, clipped))
    drifting = np.degrees(damped_sum(rng, t, [(3.7, 0.01, 0.05)], 1e-3)) + 0.1 * t
    with pytest.warns(IdentificationWarning, match="drift"):
        identify_log(_series(tmp_path, t, drifting))
    t = np.arange(0, 20, 1 / 30)
    close = np.degrees(damped_sum(rng, t, [(3.0, 0.0, 0.1), (3.9, 0.0, 0.1)], 1e-3))
    with pytest.warns(IdentificationWarning, match="too close to separate"):
        identify_log(_series(tmp_path, t, close))


@pytest.mark.parametrize(("text", "match"), [
    ("t,torsion\n0,1\n0.1,nan\n0.2,1\n", "row 3, torsion = nan is not finite"),
    ("t,torsion\n0,1\n0.2,1\n0.1,1\n", "time is not increasing at row 4"),
    ("time,torsion\n0,1\n", "unknown header"),
    ("t,a,a\n0,1,1\n", "unique"),
    ("t,torsion\n0,1\n0.1,2\n", "only 2 samples"),
])
def test_bad_series_logs(tmp_path, text, match):
    f = tmp_path / "s.csv"
    f.write_text(text)
    with pytest.raises(LogError, match=match):
        identify_log(f)


def test_flat_signal_is_an_error_not_a_crash(tmp_path):
    t = np.arange(0, 30, 0.05)
    with pytest.raises(LogError, match="no oscillation"):
        identify_log(_series(tmp_path, t, np.zeros_like(t)))
