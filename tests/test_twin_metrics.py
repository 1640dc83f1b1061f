"""The twin's metrics against closed forms: a belt at rest at a known angle and a visitor at a
known bearing; a delayed step whose delay is known."""

import math

import numpy as np
import pytest

from flyingbelt.model.motion import hold
from flyingbelt.model.simulate import simulate
from flyingbelt.twin.crowd import CrowdTracks
from flyingbelt.twin.metrics import lag_s, measure, turn_latencies
from flyingbelt.twin.targets import followed_truth, held_targets, ticks
from flyingbelt.units import DEG
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.pipeline import FrameRecord


def _standing(x, y, duration=2.0):
    """A visitor standing at (x, y) for the whole run."""
    tr = CrowdTracks()
    tr.times[1] = np.array([0.0, duration])
    tr.xy[1] = np.array([[x, y], [x, y]])
    tr.radius[1] = 0.22
    return tr


@pytest.mark.parametrize(("belt_deg", "visitor_deg"), [(50.0, 60.0), (170.0, -170.0),
                                                        (-30.0, -30.0)])
def test_facing_error_of_a_belt_at_rest_is_the_angle_between(paper, belt_deg, visitor_deg):
    t = ticks(2.0)
    crowd = _standing(1.5 * math.cos(visitor_deg * DEG), 1.5 * math.sin(visitor_deg * DEG))
    bearing, who, dist = followed_truth(crowd, t, FisheyeCamera())
    assert np.allclose(dist, 1.5) and np.all(who == 1)
    res = simulate(paper, hold(belt_deg * DEG), t[-1], dt_out_s=0.01)
    m = measure("rest", res, bearing, who)
    want = abs(math.remainder(belt_deg - visitor_deg, 360.0))  # the short way round
    assert m.facing_rms_deg == pytest.approx(want, abs=0.01)
    assert m.facing_p95_deg == pytest.approx(want, abs=0.01)
    # at rest nothing vibrates
    assert m.torsion_peak_deg < 1e-3 and m.twist_peak_deg < 1e-3 and m.nutation_peak_deg < 1e-3


def test_facing_error_spread_evenly_has_the_percentile_and_rms_of_a_uniform_ramp(paper):
    # a belt at rest at 0° and a bearing sweeping 0 .. -D evenly: |e| is the ramp k·D/(N − 1),
    # whose 95th percentile (linear interpolation) is 0.95·D and whose rms is
    # D/(N − 1)·√((N − 1)(2N − 1)/6)
    t = ticks(2.0)
    n, d_deg = t.size, 40.0
    bearing = -np.linspace(0.0, d_deg, n) * DEG
    res = simulate(paper, hold(0.0), t[-1], dt_out_s=0.01)
    m = measure("ramp", res, bearing, np.ones(n, dtype=int))
    assert m.facing_p95_deg == pytest.approx(0.95 * d_deg, abs=0.01)
    assert m.facing_rms_deg == pytest.approx(
        d_deg / (n - 1) * math.sqrt((n - 1) * (2 * n - 1) / 6), abs=0.01)


@pytest.mark.parametrize("delay_s", [0.0, 0.37, 1.25])
def test_the_lag_of_a_delayed_step_is_its_delay(delay_s):
    t = ticks(10.0)
    bearing = np.where(t >= 2.0, 90 * DEG, 10 * DEG)
    bearing[:50] = np.nan  # nobody followed in the first half second
    eps = np.where(t >= 2.0 + delay_s, 90 * DEG, 10 * DEG)
    assert lag_s(eps, bearing) == pytest.approx(delay_s, abs=1e-9)
    # the same step as a change of visitor: facing them takes the delay
    who = np.where(t >= 2.0, 2, 1)
    who[:50] = -1
    assert turn_latencies(eps, bearing, who) == [pytest.approx(delay_s, abs=1e-9)]


def test_a_small_change_of_visitor_is_not_a_turn_and_a_wrapped_one_is():
    t = ticks(6.0)
    who = np.where(t >= 2.0, 2, 1)
    eps = np.full(t.size, 175 * DEG)
    near = np.where(t >= 2.0, 175 * DEG, 170 * DEG)  # 5°: no turn
    assert turn_latencies(eps, near, who) == []
    across = np.where(t >= 2.0, -175 * DEG, 175 * DEG)  # 10° across ±180°: no turn either
    assert turn_latencies(eps, across, who) == []
    far = np.where(t >= 2.0, -100 * DEG, 175 * DEG)
    assert turn_latencies(eps, far, who) == [pytest.approx(4.0)]  # never faced: run's end


def test_held_targets_start_idle_and_follow_each_decision_after_the_delay():
    recs = [FrameRecord(0.0, [], None, None, None), FrameRecord(0.1, [], 1, 0.5, 0.5),
            FrameRecord(0.2, [], 1, None, 0.5), FrameRecord(0.3, [], 1, -1.0, -1.0)]
    t = ticks(0.6)
    got = held_targets(recs, t, delay_s=0.05)
    want = np.select([t >= 0.35, t >= 0.15], [-1.0, 0.5], 0.0)
    assert np.array_equal(got, want)


def test_the_table_marks_a_lag_at_the_end_of_the_search_and_the_csv_keeps_numbers():
    from types import SimpleNamespace

    from flyingbelt.twin import table
    from flyingbelt.twin.metrics import MAX_LAG_S, TwinMetrics

    runs = {n: SimpleNamespace(metrics=TwinMetrics(n, *([1.5] * 8), lag, 2.0, 0.0),
                               firmware="BoardModel")
            for n, lag in (("h2", MAX_LAG_S), ("none", 1.25))}
    md = table.markdown(runs).splitlines()
    assert md[2].split(" | ")[10] == f"≥ {MAX_LAG_S:g}" and md[3].split(" | ")[10] == "1.25"
    rows = [line.split(",") for line in table.csv(runs).splitlines()]
    assert [float(r[10]) for r in rows[1:]] == [MAX_LAG_S, 1.25]
