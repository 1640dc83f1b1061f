"""Profiles and the stepper model against closed forms."""

import math

import numpy as np
import pytest

from flyingbelt.planning import constant_velocity, follow_steps, s_curve, shortest_path, stepper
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


def _speeds(first, pos, dt):
    """The follower's speed in each tick [steps/s], from its positions at the tick ends."""
    return np.diff(np.concatenate([[first], pos])) / dt


def test_follower_tracks_at_the_acceleration_limit_and_falls_back_beyond_it():
    # whole-step targets at the stage's limits (720°/s² = 2 steps per tick per tick at 10 ms):
    # speed up at exactly the limit (tracked), a speed jump 3× the limit (a fallback), cruise,
    # then slow down at twice the limit (falls back again) and stop
    v_max, a_max, dt = 5000.0, 20000.0, 0.01
    dv = a_max * dt
    inc = np.concatenate([np.arange(0, 32, 2), np.full(10, 30), np.full(15, 36),
                          np.arange(36, 0, -4), np.zeros(60)])
    target = np.cumsum(inc).astype(float)
    pos, limited = follow_steps(target, np.full(target.size, target[-1]), v_max, a_max, dt)
    v = _speeds(target[0], pos, dt)
    # every tick keeps the limits, the tracking ticks included
    assert np.max(np.abs(np.diff(np.concatenate([[0.0], v])))) <= dv * (1 + 1e-6)
    assert np.max(np.abs(v)) <= v_max * (1 + 1e-9)
    # at the limit it tracks: at each tick's end it is on that tick's target
    np.testing.assert_array_equal(pos[:16], target[:16])
    # a tick that ends off its target did not track: it counts as limited (and some must).
    # (Tracking reaches the target in whole steps: a fallback's fraction of a step remains.)
    off = int(np.sum(np.abs(pos - target) > 0.5 + 1e-9))
    assert off > 0 and limited >= off
    assert limited <= off + 10  # a fallback may land on the target, but not often
    assert pos[-1] == pytest.approx(target[-1], abs=0.5) and v[-1] == 0.0


def test_stepper_keeps_the_acceleration_limit_on_a_reference_beyond_it():
    # a reference accelerating at 1.5× the stage's limit, through the public stepper model
    t = np.arange(0, 6.001, 0.01)
    a_ref, a_max, v_max = 1080 * DEG, 720 * DEG, 180 * DEG
    ref = np.where(t < 1.0 / 6, 0.5 * a_ref * t**2, a_ref / 72 + 180 * DEG * (t - 1.0 / 6))
    ref = np.minimum(ref, math.pi)
    motion, rep = stepper(t, ref, v_max, a_max)
    step = 2 * math.pi / 10000
    ticks = np.append(t, t[-1] + 0.01)
    x = motion(ticks)[0]
    v = np.diff(x) / 0.01
    assert np.max(np.abs(np.diff(v))) <= a_max * 0.01 * (1 + 1e-6)
    assert np.max(np.abs(v)) <= v_max * (1 + 1e-9)
    assert rep.limited_s >= 0.05  # it could not track while the reference accelerated
    assert x[-1] == pytest.approx(round(math.pi / step) * step, abs=step / 2)


def test_follower_never_tracks_beyond_the_speed_limit():
    # a reference that speeds up within the acceleration limit to 1.4× the speed limit: the
    # follower tracks up to the limit, then falls back and holds the limit until it can stop
    v_max, a_max, dt = 5000.0, 20000.0, 0.01
    inc = np.concatenate([np.arange(0, 70, 2), np.full(40, 70), np.arange(70, 0, -2),
                          np.zeros(100)])
    target = np.cumsum(inc).astype(float)
    pos, limited = follow_steps(target, np.full(target.size, target[-1]), v_max, a_max, dt)
    v = _speeds(target[0], pos, dt)
    assert np.max(np.abs(v)) <= v_max * (1 + 1e-9)
    assert np.max(np.abs(v)) >= 0.99 * v_max  # it does run at the limit
    assert np.max(np.abs(np.diff(np.concatenate([[0.0], v])))) <= a_max * dt * (1 + 1e-6)
    assert limited >= int(np.sum(inc * 100 > v_max))
    assert pos[-1] == pytest.approx(target[-1], abs=0.5) and v[-1] == 0.0


def _ramp_reference(x0, f, a_dt2, phase):
    """A smooth reference [steps] from rest at x0: speeding up at f·a for 20 ticks, cruising for
    30, slowing at f·a to rest, holding; starting ``phase`` of a tick after a tick (so its
    samples are not whole steps)."""
    a, t1, t2 = f * a_dt2, 20.0, 30.0
    v = a * t1
    t = np.clip(np.arange(101) - phase, 0.0, None)
    u = np.clip(t - t1 - t2, 0.0, t1)
    q = np.where(t <= t1, 0.5 * a * t**2,
                 np.where(t <= t1 + t2, 0.5 * a * t1**2 + v * (t - t1),
                          0.5 * a * t1**2 + v * t2 + v * u - 0.5 * a * u**2))
    return x0 + q


def _half_away(x):
    return np.sign(x) * np.floor(np.abs(x) + 0.5)  # lround


@pytest.mark.parametrize("x0, phase", [(0.13, 0.3), (0.37, 0.55), (0.71, 0.77), (-0.29, 0.91),
                                       (1234.9, 0.45)])
def test_follower_takes_whole_step_rounding_as_quantisation_not_acceleration(x0, phase):
    # a smooth reference at exactly the acceleration limit (720°/s² = 2 steps/tick² at 10 ms),
    # rounded to whole steps: its rounded second differences exceed the limit, so without the
    # smooth reference the follower falls back; with it, it tracks every tick, on the rounded
    # target at each tick's end (within half a step of the smooth one), its whole-step rate
    # changing by at most a·dt² per tick plus 2 steps, over any span of ticks
    v_max, a_max, dt = 5000.0, 20000.0, 0.01
    a_dt2 = a_max * dt * dt
    s = _ramp_reference(x0, 1.0, a_dt2, phase)
    r = _half_away(s)
    rest = np.full(r.size, r[-1])
    assert np.max(np.abs(np.diff(r, 2))) > a_dt2 + 0.5  # the rounding really exceeds it
    pos, limited = follow_steps(r, rest, v_max, a_max, dt, smooth_steps=s)
    assert limited == 0
    np.testing.assert_array_equal(pos, r)
    assert np.max(np.abs(pos - s)) <= 0.5
    inc = np.diff(np.concatenate([[r[0]], pos]))
    span = np.abs(np.arange(inc.size)[:, None] - np.arange(inc.size)[None, :])
    assert np.max(np.abs(inc[:, None] - inc[None, :]) - a_dt2 * span) <= 2.0 + 1e-9
    assert follow_steps(r, rest, v_max, a_max, dt)[1] > 0  # without it: the old fallback
    # beyond the limit it still falls back, and the stage keeps a·dt² per tick (± 2 steps)
    for f in (1.05, 1.2):
        s2 = _ramp_reference(x0, f, a_dt2, phase)
        r2 = _half_away(s2)
        pos2, limited2 = follow_steps(r2, np.full(r2.size, r2[-1]), v_max, a_max, dt,
                                      smooth_steps=s2)
        inc2 = np.diff(np.concatenate([[r2[0]], np.floor(pos2 + 0.5)]))  # whole steps
        assert limited2 > 0
        assert np.max(np.abs(inc2[:, None] - inc2[None, :]) - a_dt2 * span) <= 2.0 + 1e-9


def test_stepper_tracks_a_reference_at_the_acceleration_limit():
    # the public model on a reference that speeds up and slows down at exactly 720°/s²: the
    # stage is on the rounded reference one tick later, all along, never limited
    dt, a_max, v_max = 0.01, 720 * DEG, 180 * DEG
    step = 2 * math.pi / 10000
    s = _ramp_reference(0.0, 1.0, a_max / step * dt * dt, 0.4) * step + 0.3 * step
    t = np.arange(s.size) * dt
    motion, rep = stepper(t, s, v_max, a_max)
    assert rep.limited_s == 0.0
    x = motion(np.append(t, t[-1] + dt))[0][1:]
    np.testing.assert_allclose(x, np.round(s / step) * step, atol=1e-9)
    assert rep.max_lag_rad == pytest.approx(0.0, abs=1e-9)


def test_a_smooth_reference_never_jumps_the_stages_rate():
    # whatever the smooth reference says (here: at rest for two ticks), the stage's whole-step
    # rate changes by at most a·dt² + 2 steps per tick: tracked up to 10 steps per tick, it is
    # not stopped dead by a target that stands still, it brakes (a fallback)
    target = np.array([0.0, 2, 6, 12, 20, 30, 30])
    smooth = np.array([np.nan, np.nan, np.nan, np.nan, 7.0, 7.0, 7.0])
    pos, limited = follow_steps(target, np.full(7, 1e9), 5000.0, 20000.0, 0.01, smooth)
    np.testing.assert_allclose(pos[:6], target[:6], atol=1e-9)
    assert limited == 1
    assert pos[6] - pos[5] == pytest.approx(10.0 - 2.0)  # braking at a: 2 steps per tick less
