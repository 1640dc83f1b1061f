"""The K-FIR router: K = 1 is the single shaper, linearity, routing by size, bad input."""

import math

import numpy as np
import pytest

from flyingbelt.moves import MoveStrategy, RouterStream, route_filter, route_index, single
from flyingbelt.moves.router import split_targets
from flyingbelt.shaping import Shaper, ShaperStream


def _shaper(n, seed, ts=0.01):
    taps = np.random.default_rng(seed).random(n)
    return Shaper(taps / taps.sum(), ts, kind="random")


def _targets(seed, n=400):
    rng = np.random.default_rng(seed)
    jumps = np.where(rng.random(n) < 0.05, rng.uniform(-3, 3, n), 0.0)
    return np.round(np.cumsum(jumps) * 1000)  # whole steps, as the firmware's limiter gives


def test_router_with_one_class_is_the_shaper_bit_for_bit():
    s = _shaper(37, 1)
    x = _targets(2)
    ref = ShaperStream(s.taps.astype(np.float32), np.float32(5.0)).run(x)
    got = RouterStream([s], [], initial=5.0).run(x)
    assert np.array_equal(got, ref)  # same float32 operations in the same order
    assert np.array_equal(single(s).filter(x, initial=5.0), s.filter(x, initial=5.0))


def test_routed_outputs_sum_to_the_target_once_every_class_is_still():
    shapers = [_shaper(5, 3), _shaper(40, 4), _shaper(90, 5)]
    edges = [500.0, 2000.0]
    x = np.concatenate([_targets(6), np.full(100, _targets(6)[-1])])
    y = route_filter(shapers, edges, x, initial=0.0)
    assert y[-1] == pytest.approx(x[-1], abs=1e-9 * max(1.0, abs(x[-1])))
    u = split_targets(x, edges, 3, initial=0.0)
    assert np.array_equal(u.sum(axis=0), x)  # the classes' inputs always add up to the target
    y32 = RouterStream(shapers, edges).run(x)
    assert abs(float(y32[-1]) - x[-1]) < 1e-3 * max(1.0, abs(x[-1]))
    assert np.max(np.abs(y32 - y)) < 1e-5 * max(1.0, np.max(np.abs(x)))


def test_a_single_step_goes_through_its_class_shaper_only():
    shapers = [_shaper(5, 7), _shaper(40, 8)]
    x = np.zeros(120)
    x[1:] = 3000.0  # above the edge: the large class
    y = route_filter(shapers, [1000.0], x, initial=0.0)
    assert np.allclose(y, shapers[1].filter(x, initial=0.0), atol=1e-9)
    x[1:] = -800.0  # below it (by size, either direction): the small class
    assert np.allclose(route_filter(shapers, [1000.0], x, initial=0.0),
                       shapers[0].filter(x, initial=0.0), atol=1e-9)


def test_route_index_by_size():
    edges = [1.0, 2.0]
    assert [route_index(d, edges) for d in (0.1, -1.0, 1.5, -1.99, 2.5, 1e9)] == [0, 0, 1, 1,
                                                                                  2, 2]


@pytest.mark.parametrize("edges, msg", [([2.0, 1.0], "increasing"), ([1.0], "need 2 edges"),
                                        ([-1.0, 1.0], "positive"),
                                        ([1.0, math.nan], "finite")])
def test_bad_edges_are_named(edges, msg):
    with pytest.raises(ValueError, match=msg):
        RouterStream([_shaper(3, 1), _shaper(3, 2), _shaper(3, 3)], edges)


def test_bad_inputs_are_named():
    with pytest.raises(ValueError, match="finite"):
        route_index(math.inf, [1.0])
    with pytest.raises(ValueError, match="share one Ts"):
        MoveStrategy((_shaper(3, 1, 0.01), _shaper(3, 2, 0.001)), (1.0,))


def test_router_stream_is_the_per_class_streams_summed_in_float32():
    shapers = [_shaper(5, 9), _shaper(40, 10), _shaper(90, 11)]
    edges = [500.0, 2000.0]
    x = _targets(12)  # whole steps: the class inputs are exact in float32, the outputs are not
    u = split_targets(x, edges, 3, initial=x[0]).astype(np.float32)
    outs = [s.stream(float(u[k][0]) if k == 0 else 0.0).run(u[k])
            for k, s in enumerate(shapers)]
    want = np.float32(np.float32(outs[0] + outs[1]) + outs[2])
    assert np.array_equal(RouterStream(shapers, edges, initial=float(x[0])).run(x), want)
