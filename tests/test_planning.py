"""Profiles and the stepper model against closed forms."""

import math

import numpy as np
import pytest

from flyingbelt.planning import constant_velocity, s_curve, shortest_path, stepper
from flyingbelt.units import DEG


@pytest.mark.parametrize(("target", "previous", "expected"), [
    (-179, 179, 181), (179, -179, -181), (10, 350, 370), (0, 720, 720), (90, -270, -270),
])
def test_shortest_path_wraps(target, previous, expected):
    assert shortest_path(target * DEG, previous * DEG) / DEG == pytest.approx(expected)


def test_shortest_path_respects_the_range():
    # from 170° the short way to −170° leaves [−180°, 180°]: it goes the long way instead
    got = shortest_path(-170 * DEG, 170 * DEG, (-math.pi, math.pi))
    assert got / DEG == pytest.approx(-170)
    with pytest.raises(ValueError, match="finite"):
        shortest_path(float("nan"), 0.0)


def test_constant_velocity_profile():
    m = constant_velocity(math.pi, 60 * DEG)
    a = m(np.array([0.0, 1.5, 3.0, 4.0]))
    assert a[0] == pytest.approx([0, math.pi / 2, math.pi, math.pi])
    assert m.jumps == (0.0, 3.0)  # the velocity jumps where the move starts and stops


def test_s_curve_respects_its_limits_and_arrives():
    v, acc, jerk = 60 * DEG, 45 * DEG, 45 * DEG
    m, duration = s_curve(math.pi, v, acc, jerk)
    t = np.linspace(0, duration, 4000)
    a = m(t)
    assert a[0, -1] == pytest.approx(math.pi, abs=1e-9)
    assert np.max(np.abs(a[1])) <= v * (1 + 1e-3)
    assert np.max(np.abs(a[2])) <= acc * (1 + 2e-2)
    j = np.diff(a[2]) / np.diff(t)
    assert np.max(np.abs(j)) <= jerk * 1.1
    # the time-optimal S-curve for these limits: 3 phases of jerk... duration in closed form
    t_j = acc / jerk
    t_a = v / acc - t_j  # constant-acceleration time (the acceleration limit is reached)
    t_v = (math.pi - v * (2 * t_j + t_a)) / v
    assert duration == pytest.approx(4 * t_j + 2 * t_a + t_v, rel=1e-6)


def test_stepper_follower_tracks_one_tick_late_and_reports_a_step():
    t = np.arange(0, 10.001, 0.01)
    u = np.minimum(t / 5.0, 1.0)  # a cycloidal 90° in 5 s, rest to rest: ≤ 36°/s, ≤ 23°/s²
    ref = 90 * DEG * (u - np.sin(2 * np.pi * u) / (2 * np.pi))  # well inside 180°/s, 720°/s²
    motion, rep = stepper(t, ref, 180 * DEG, 720 * DEG)
    step = 2 * math.pi / 10000
    assert rep.limited_s == 0.0
    assert rep.max_lag_rad <= 0.5 * step  # at the (rounded) reference of the tick before
    got = motion(t[1:])[0]
    np.testing.assert_allclose(got, np.round(ref[:-1] / step) * step, atol=1e-9)
    jump = np.where(t > 0, math.pi, 0.0)
    motion, rep = stepper(t, jump, 180 * DEG, 720 * DEG)
    assert rep.limited_s > 0
    # a trapezoid: π/v + v/a = 1 s + 0.25 s, then at rest on the target with no overshoot
    path = motion(t)[0]
    arrive = t[np.flatnonzero(np.abs(path - math.pi) > step)[-1] + 1]
    assert arrive == pytest.approx(1.25, abs=0.03)
    assert path.max() <= math.pi + step


def test_stepper_chase_lags_a_moving_target_by_v2_over_2a():
    t = np.arange(0, 10.001, 0.01)
    v, a = 30 * DEG, 720 * DEG
    ramp = np.minimum(t, 5.0) * v
    motion, _ = stepper(t, ramp, 180 * DEG, a, mode="chase")
    lag = ramp - motion(t)[0]
    during = (t > 1.0) & (t < 5.0)
    # AccelStepper's moveTo: the lag that lets it still stop on the target, v²/(2a), plus up
    # to one 10 ms hold of the reference (v·Ts) and a step
    assert np.median(lag[during]) == pytest.approx(v**2 / (2 * a) + v * 0.005, rel=0.25)
    assert motion(10.0)[0][0] == pytest.approx(5 * v, abs=2 * math.pi / 10000)
    with pytest.raises(ValueError, match="mode"):
        stepper(t, ramp, 180 * DEG, a, mode="fast")
