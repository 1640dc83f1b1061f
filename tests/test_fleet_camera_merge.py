"""One identity per visitor across overlapping cameras, against the rendered scene's truth."""

import collections
import math

import numpy as np

from flyingbelt.fleet.coordinator import run_vision
from flyingbelt.fleet.fusion import FloorMap
from flyingbelt.fleet.installation import Belt, Camera, Installation
from flyingbelt.fleet.scene import MultiCameraScene
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.synthetic import Walker


def small_installation():
    model = FisheyeCamera(width=400, height=300, f_px=100.0, height_m=2.5)
    cams = (Camera("a", model, 0.0, 0.0, 0.0, 2.5), Camera("b", model, 2.5, 0.0, math.pi / 2, 2.5))
    belts = (Belt("1", 0.0, 1.2, 0.0), Belt("2", 2.5, -1.2, math.pi / 2))
    return Installation(belts, cams)


def test_floor_map_joins_two_cameras_and_hands_over():
    rng = np.random.default_rng(1)
    fm = FloorMap(gate_m=0.7, coast_s=1.0)
    gids_a, gids_b = set(), set()
    for k in range(200):  # A walks from camera a's field through both into b's only
        t = 0.1 * k
        xa = -2.0 + 0.03 * k
        xb = 4.0 - 0.03 * k       # B walks the other way, 1.5 m aside
        obs = []
        for cam, lo, hi, tid in (("a", -3.0, 2.0, 1), ("b", 0.5, 5.0, 7)):
            if lo <= xa <= hi:
                obs.append((cam, tid, xa + rng.normal(0, 0.05), 0.0 + rng.normal(0, 0.05)))
            if lo <= xb <= hi:
                obs.append((cam, tid + 1, xb + rng.normal(0, 0.05), 1.5 + rng.normal(0, 0.05)))
        for v in fm.update(t, obs):
            (gids_a if abs(v.y_m) < 0.75 else gids_b).add(v.gid)
    assert len(gids_a) == 1
    assert len(gids_b) == 1 and gids_a != gids_b


def test_two_people_close_together_stay_two():
    fm = FloorMap(gate_m=0.7)
    for k in range(50):
        seen = fm.update(0.1 * k, [("a", 1, 0.0, 0.0), ("a", 2, 0.5, 0.0),
                                   ("b", 5, 0.02, 0.01), ("b", 6, 0.52, -0.01)])
        assert len(seen) == 2
        assert all(v.cameras == {"a", "b"} for v in seen)


def test_rendered_visitors_keep_one_identity_through_the_overlap():
    inst = small_installation()
    walkers = [Walker(1, (-2.2, 0.4), (4.7, -0.4), 3.0, 20.0),    # a → overlap → b
               Walker(2, (4.7, 0.6), (-2.2, -0.6), 3.0, 20.0)]    # b → a, crossing 1
    scene = MultiCameraScene(inst.cameras, walkers, fps=10.0, duration_s=20.0)
    steps = run_vision(inst, scene.frames())
    ids = collections.defaultdict(collections.Counter)
    present = collections.Counter()
    errors, both = [], 0
    for s in steps:
        both += sum(n == 2 for *_, n in s.visitors)
        truth = scene.truth(s.t)
        for pid, x, y in truth:
            if s.t < 4.0 or not any(math.hypot(x - c.x_m, y - c.y_m) <= c.range_m - 0.3
                                    for c in inst.cameras):
                continue
            if any(q != pid and math.hypot(x - qx, y - qy) < 0.5 for q, qx, qy in truth):
                continue  # the two are at one place: whose is whose is undefined here
            present[pid] += 1
            d = sorted((math.hypot(x - vx, y - vy), g) for g, vx, vy, _ in s.visitors)
            if d and d[0][0] < 0.5:
                ids[pid][d[0][1]] += 1
                errors.append(d[0][0])
    dominant = {pid: ids[pid].most_common(1)[0] for pid in present}
    for pid, (_gid, n) in dominant.items():
        assert n >= 0.95 * present[pid], (pid, ids[pid], present[pid])
        assert sum(ids[pid].values()) == n, f"visitor {pid} got more than one identity"
    assert len({g for g, _ in dominant.values()}) == len(dominant)
    assert both >= 40  # frames × visitors that both cameras saw at once: the overlap was used
    assert float(np.sqrt(np.mean(np.square(errors)))) < 0.15  # floor position [m]
