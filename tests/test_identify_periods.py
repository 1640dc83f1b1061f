"""Stopwatch period logs: estimates, intervals, outliers, and bad logs."""

import math
import warnings

import numpy as np
import pytest

from flyingbelt.identify import IdentificationWarning, LogError, identify_log
from flyingbelt.identify.logs import PeriodTrial, read_period_log
from flyingbelt.identify.periods import estimate_periods


def _trials(rng, period, n, cycles=10, sd=0.1, name="torsion"):
    return [PeriodTrial(name, cycles, cycles * period + rng.normal(0, sd) - rng.normal(0, sd))
            for _ in range(n)]


def test_interval_covers_the_truth_at_its_rate():
    rng = np.random.default_rng(0)
    w_true = 3.7
    hits = 0
    runs = 400
    for _ in range(runs):
        est = estimate_periods(_trials(rng, 2 * math.pi / w_true, 5))[0]
        hits += est.omega_ci[0] <= w_true <= est.omega_ci[1]
    assert 0.91 <= hits / runs <= 0.99  # stated 95 %


def test_outlier_is_dropped_and_named():
    rng = np.random.default_rng(1)
    trials = [*_trials(rng, 1.7, 5), PeriodTrial("torsion", 9, 17.0)]  # lost count
    with pytest.warns(IdentificationWarning, match="9 cycles in 17 s"):
        est = estimate_periods(trials)[0]
    assert est.trials_used == 5 and est.outliers == (5,)
    assert est.period_s == pytest.approx(1.7, abs=0.01)


def test_single_trial_warns_and_uses_the_model():
    with pytest.warns(IdentificationWarning, match="single trial"):
        est = estimate_periods([PeriodTrial("swing", 20, 48.8)])[0]
    assert est.period_sd_s == pytest.approx(math.sqrt(2) * 0.1 / 20)


def test_committed_period_log_recovers_the_model():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ident = identify_log("data/logs/periods_paper.csv")
    truth = {"swing": 2.5748, "torsion": 3.7333}
    for m in ident.modes:
        assert m.omega_ci[0] <= truth[m.name] <= m.omega_ci[1]
        assert m.omega == pytest.approx(truth[m.name], rel=0.005)
        assert m.xi is None
    assert any("dropped 1 outlying" in v for v in ident.verdicts)


@pytest.mark.parametrize(("text", "match"), [
    ("mode,cycle,seconds\ntorsion,10,17\n", "unknown header"),
    ("mode,cycles,seconds\ntorsion,10,nan\n", "row 2, seconds = nan is not finite"),
    ("mode,cycles,seconds\ntorsion,ten,17\n", "row 2, cycles = 'ten' is not a number"),
    ("mode,cycles,seconds\ntorsion,10\n", "row 2 has 2 fields"),
    ("mode,cycles,seconds\ntorsion,0,17\n", "must be > 0"),
    ("mode,cycles,seconds\n", "no trials"),
    ("", "empty"),
])
def test_bad_period_logs(tmp_path, text, match):
    f = tmp_path / "p.csv"
    f.write_text(text)
    with pytest.raises(LogError, match=match):
        identify_log(f) if "unknown" in match or "empty" in match else read_period_log(f)
