"""Settle criteria on cases with a known answer, and on the nonlinear model."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from flyingbelt.moves.settle import move_settle, settled_from
from flyingbelt.units import DEG


def test_settled_from_an_exponential():
    t = np.linspace(0, 10, 100001)
    m = settled_from(t, np.exp(-t), 0.01)
    assert m == pytest.approx(math.log(100), abs=2e-4)
    assert math.exp(-m) <= 0.01 < math.exp(-(m - 1e-4))  # the first sample inside for good
    assert settled_from(t, np.cos(t), 0.5) == math.inf  # outside at the end: never
    assert settled_from(t, np.zeros_like(t), 1e-9) == 0.0
    y = np.exp(-t)
    y[500] = math.nan  # NaN is never "inside"
    assert settled_from(t, y, 2.0) == t[501]


def _fake(t, alpha, torsion, twist):
    x = np.zeros((t.size, 6))
    x[:, 3] = twist + alpha
    return SimpleNamespace(t=t, alpha=np.vstack([alpha, 0 * t, 0 * t]), x=x,
                           torsion_error=torsion, nutation_error=0 * t)


def test_the_slowest_criterion_sets_the_settle_time():
    t = np.linspace(0, 30, 30001)
    target = 90 * DEG
    alpha = target * np.clip(t / 4, 0, 1)  # arrives at 4 s: within 0.5° from 3.978 s
    tors = 2 * DEG * np.exp(-(t - 6).clip(0)) * np.sin(3 * t)  # 2° until 6 s, then decays
    twist = np.where((t > 0.5) & (t < 5), 1 * DEG, 0.0)
    m = move_settle(_fake(t, alpha, tors, twist), target)
    # |tors| ≤ 0.5° for good once 2e^{−(t−6)} ≤ 0.5 — the last peak of |sin 3t| before that
    bound = 6 + math.log(4)
    assert 5.0 < m.settle_s <= bound + 1e-3
    assert m.settle_s > bound - math.pi / 3  # within one half period of the envelope's crossing
    late_twist = np.where((t > 0.5) & (t < 9), 1 * DEG, 0.0)
    assert move_settle(_fake(t, alpha, tors, late_twist), target).settle_s == t[t >= 9][0]
    arrive = move_settle(_fake(t, alpha, 0 * t, 0 * t), target)
    assert arrive.settle_s == pytest.approx(4 * (1 - 0.5 / 90), abs=2e-3)
    stays = move_settle(_fake(t, alpha, 0.6 * DEG * np.cos(3 * t), 0 * t), target)
    assert stays.settle_s == math.inf and stays.torsion_pkpk_deg == pytest.approx(1.2, abs=1e-3)


def test_settles_only_if_it_stays_for_the_hold_time():
    t = np.linspace(0, 10, 10001)
    late = np.where((t > 1) & (t < 7), 1.0, 0.0) * DEG
    m = move_settle(_fake(t, 0 * t + 0.1, late, 0 * t), 0.1)
    assert m.settle_s == math.inf  # inside for the last 3 s only, less than the 5 s hold
    assert move_settle(_fake(t, 0 * t + 0.1, late, 0 * t), 0.1, hold_s=2.0).settle_s == \
        pytest.approx(7.0, abs=1e-3)
