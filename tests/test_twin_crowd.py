"""The twin's crowd: JuPedSim keeps visitors apart and round the belts; seeded runs repeat."""

import itertools
import math

import numpy as np
import pytest

from flyingbelt.twin.crowd import BELT_KEEP_OUT_M, Plan, Room, simulate_crowd


def _closest(tracks):
    """The smallest centre distance between two visitors, and from a visitor to the belt's
    axis, over every recorded instant."""
    pair, belt = math.inf, math.inf
    for t in sorted({float(t) for ts in tracks.times.values() for t in ts}):
        here = tracks.present(t)
        belt = min([belt, *(math.hypot(x, y) for _, x, y in here)])
        for (_, xa, ya), (_, xb, yb) in itertools.combinations(here, 2):
            pair = min(pair, math.hypot(xa - xb, ya - yb))
    return pair, belt


def test_visitors_walking_at_each_other_keep_apart():
    # head-on along almost the same line, away from the belt
    plans = [Plan(1, 0.5, (-3.5, -2.0), ((3.0, -2.0, 0.0),), (3.9, -2.0), 0.22),
             Plan(2, 0.5, (3.5, -1.95), ((-3.0, -1.95, 0.0),), (-3.9, -1.95), 0.22)]
    tracks = simulate_crowd(12.0, plans)
    pair, _ = _closest(tracks)
    assert pair >= 2 * 0.22  # their bodies never overlap
    for pid in (1, 2):  # and both got across
        assert abs(tracks.xy[pid][-1, 0]) > 3.0


def test_a_visitor_whose_way_crosses_the_belt_walks_round_it():
    plans = [Plan(1, 0.5, (-3.5, 0.0), ((3.0, 0.0, 0.0),), (3.9, 0.0), 0.22)]
    tracks = simulate_crowd(15.0, plans)
    _, belt = _closest(tracks)
    assert belt >= BELT_KEEP_OUT_M + 0.22 - 0.02  # the body keeps out of the belt's circle
    assert tracks.xy[1][-1, 0] > 3.0


def test_the_default_scene_stops_and_keeps_everyone_apart():
    tracks = simulate_crowd(60.0)
    pair, belt = _closest(tracks)
    assert pair >= 2 * 0.22 and belt >= BELT_KEEP_OUT_M
    # visitor 1 stops 12 s at its first waypoint: a stretch where it does not move
    xy, t = tracks.xy[1], tracks.times[1]
    still = np.hypot(*np.diff(xy, axis=0).T) < 1e-3
    longest = max(len(list(g)) for k, g in itertools.groupby(still) if k)
    assert longest * (t[1] - t[0]) >= 11.0


def test_a_seed_repeats_the_crowd_and_another_changes_it():
    a, b, c = simulate_crowd(20.0, seed=3), simulate_crowd(20.0, seed=3), simulate_crowd(20.0)
    for pid in a.times:
        assert np.array_equal(a.times[pid], b.times[pid])
        assert np.array_equal(a.xy[pid], b.xy[pid])
    assert any(not np.array_equal(a.xy[p], c.xy[p]) for p in a.times if a.xy[p].size)


def test_bad_durations_are_refused():
    for d in (0.0, -1.0, math.nan):
        with pytest.raises(ValueError, match="duration"):
            simulate_crowd(d)


def test_a_room_has_its_belts_as_holes():
    room = Room(belts=((0.0, 0.0), (2.0, 1.0)))
    poly = room.polygon()
    assert len(poly.interiors) == 2
    assert poly.area == pytest.approx(8 * 6 - 2 * math.pi * BELT_KEEP_OUT_M**2, rel=0.03)


def test_a_visitor_whose_door_is_taken_enters_once_it_is_free():
    # the first stands 5 s half a metre inside the door; the second arrives meanwhile
    plans = [Plan(1, 0.5, (-3.5, 0.0), ((-3.0, 0.0, 5.0),), (3.9, 0.0)),
             Plan(2, 1.0, (-3.5, 0.0), ((3.0, 1.0, 0.0),), (3.9, 1.0))]
    tracks = simulate_crowd(12.0, plans)
    first, second = tracks.times[1], tracks.times[2]
    assert first[0] == pytest.approx(0.5)
    assert second[0] > 1.0  # not on top of the first
    assert second.size > 0 and second[0] < 11.0  # but it did come in
    pair, _ = _closest(tracks)
    assert pair >= 2 * 0.22


@pytest.mark.parametrize(("belts", "plans", "message"), [
    (((3.9, 0.0),), [], "belt 1 at \\(3.9, 0\\) m is not inside the 8 × 6 m room"),
    (((0.0, 0.0), (0.8, 0.0)), [], "belts 1 and 2 are 0.80 m apart"),
    (((0.0, 0.0),), [Plan(1, 0.5, (-3.5, 0.0), ((0.3, 0.3, 0.0),), (3.9, 0.0))],
     "visitor 1: \\(0.3, 0.3\\) m is inside belt 1's keep-out circle"),
    (((0.0, 0.0),), [Plan(1, 0.5, (-4.5, 0.0), ((2.0, 2.0, 0.0),), (3.9, 0.0))],
     "visitor 1: \\(-4.5, 0\\) m is outside the room"),
])
def test_impossible_rooms_and_plans_are_refused(belts, plans, message):
    with pytest.raises(ValueError, match=message):
        simulate_crowd(5.0, plans, Room(belts=belts))
