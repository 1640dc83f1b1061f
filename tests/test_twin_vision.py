"""The twin's camera and vision: tracks agree with the crowd's ground truth; a seed repeats the
whole perception."""

import math

import numpy as np
import pytest

from flyingbelt.fleet.installation import Belt
from flyingbelt.twin.perception import floor_xy, track_errors
from flyingbelt.twin.run import TwinConfig, perceive
from flyingbelt.twin.targets import belt_targets, followed_truth, held_targets


@pytest.fixture(scope="module")
def seen():
    return perceive(TwinConfig(duration_s=15.0), progress=False)


def test_vision_tracks_are_where_the_visitors_are(seen):
    crowd, records, _, _, _, camera = seen
    err = track_errors(records, crowd, camera)
    assert err.size > 100
    # stated error: median 5 cm, 90 % of tracks within 10 cm (the rest: a track coasting on
    # after its visitor left)
    assert np.median(err) <= 0.05
    assert np.percentile(err, 90) <= 0.10


def test_every_visitor_who_stays_is_tracked(seen):
    crowd, records, _, _, _, camera = seen
    learnt = 2.5  # the background model's warm-up and a track's confirmation
    for pid in crowd.times:
        ts = crowd.times[pid]
        if ts.size == 0 or min(ts[-1], 15.0) - max(ts[0], learnt) < 2.0:
            continue
        near = [r for r in records if crowd.position(pid, r.t) is not None and any(
            math.dist(floor_xy(a, d, camera), crowd.position(pid, r.t)) < 0.3
            for _, a, d, _, _ in r.visitors)]
        assert len(near) >= 10, f"visitor {pid} was hardly tracked"


def test_the_followed_visitor_is_faced_by_the_vision_target(seen):
    _, records, t, bearing, who, _ = seen
    target = held_targets(records, t, delay_s=0.0)
    ok = (who >= 0) & (t > 6.0)  # once the first visitor stands, the second passes by
    diff = np.abs(np.degrees(np.arctan2(np.sin(target - bearing), np.cos(target - bearing))))
    assert np.mean(diff[ok] < 5.0) > 0.8


def test_a_seed_repeats_the_perception(seen):
    # the first 8 s of the 15 s scene again: the same crowd, frames and tracks
    again = perceive(TwinConfig(duration_s=8.0), progress=False)
    assert len(again[1]) == 80
    for a, b in zip(seen[1], again[1], strict=False):
        assert (a.t, a.visitors, a.chosen, a.target) == (b.t, b.visitors, b.chosen, b.target)
    other = perceive(TwinConfig(duration_s=8.0, seed=1), progress=False)
    assert any(a.visitors != b.visitors for a, b in zip(again[1], other[1], strict=True))


def test_the_coordinator_picks_for_the_belt_under_the_camera_what_the_pipeline_does(seen):
    _, records, t, _, _, camera = seen
    b1 = Belt("b1", 0.0, 0.0, camera.home_rad)
    got = belt_targets(records, camera, [b1], t, 0.1)["b1"]
    assert np.array_equal(got, held_targets(records, t, 0.1))


def test_a_second_belt_faces_its_own_nearest_visitor(seen):
    crowd, records, t, _, _, camera = seen
    b2 = Belt("b2", 2.5, 1.5, camera.home_rad)
    target = belt_targets(records, camera, [b2], t, 0.0)["b2"]
    bearing, who, _ = followed_truth(crowd, t, camera, (2.5, 1.5))
    ok = (who >= 0) & (t > 6.0)
    diff = np.abs(np.degrees(np.arctan2(np.sin(target - bearing), np.cos(target - bearing))))
    assert np.mean(diff[ok] < 5.0) > 0.8
    # and that is not where the belt under the camera looks
    b1 = followed_truth(crowd, t, camera)[0]
    assert np.mean(np.abs(np.arctan2(np.sin(b1 - bearing), np.cos(b1 - bearing)))[ok]
                   > 10 * math.pi / 180) > 0.5
