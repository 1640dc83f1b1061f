"""Each belt faces its own nearest visitor, in its own home frame: the policies against an
independent computation, and the whole chain coordinator → broker → agent → board."""

import math

import numpy as np
from waiting import wait_for

from flyingbelt.fleet.coordinator import BeltPolicies, TargetStreamer
from flyingbelt.fleet.fusion import Visitor
from flyingbelt.fleet.installation import Belt, Installation
from flyingbelt.fleet.sim import SimFleet


def belts():
    return (Belt("1", 0.0, 0.0, 0.0), Belt("2", 3.0, 0.0, math.radians(90.0)),
            Belt("3", 1.5, 2.0, math.radians(-135.0)))


def test_each_belt_gets_the_angle_of_its_own_nearest_visitor():
    rng = np.random.default_rng(7)
    inst = Installation(belts(), ())
    pol = BeltPolicies(inst, threshold_rad=0.0)
    bx = np.array([b.x_m for b in inst.belts])
    by = np.array([b.y_m for b in inst.belts])
    home = np.array([b.home_rad for b in inst.belts])
    for k in range(200):
        pts = rng.uniform(-2, 5, (rng.integers(1, 5), 2))
        targets = pol.update(0.1 * k, [Visitor(i, x, y, 0.1 * k) for i, (x, y) in
                                       enumerate(pts)])
        d = np.hypot(pts[None, :, 0] - bx[:, None], pts[None, :, 1] - by[:, None])
        near = pts[np.argmin(d, axis=1)]
        want = np.angle(np.exp(1j * (np.arctan2(near[:, 1] - by, near[:, 0] - bx) - home)))
        got = np.array([targets[b.id] for b in inst.belts])
        assert np.allclose(np.angle(np.exp(1j * (got - want))), 0.0, atol=1e-12)


def test_targets_reach_each_belt_through_the_broker(tmp_path):
    inst = Installation(belts()[:2], ())
    visitor = Visitor(1, 1.0, 1.5, 0.0)  # the same person, seen from two belts
    targets = BeltPolicies(inst).update(0.0, [visitor])
    with SimFleet(inst=inst, lockstep=True, directory=tmp_path) as fleet, \
            fleet.client() as coord:
        assert all(r.ok for r in coord.home(["1", "2"]))
        streamer = TargetStreamer(coord.client, ["1", "2"]).start()
        for b, a in targets.items():
            streamer.set(b, a)

        def status(b):
            return dict(f.split("=", 1) for f in coord.command(b, "STATUS").split("*")[0].split()
                        if "=" in f)

        assert wait_for(lambda: all(int(status(b)["frames"]) >= 20 for b in ("1", "2")), 30,
                        0.2)
        streamer.stop()
        for b in ("1", "2"):
            st = status(b)
            want_steps = math.degrees(targets[b]) / 360.0 * 10000
            assert abs(int(st["target"]) - want_steps) <= 1, (b, st["target"], want_steps)
    assert abs(math.degrees(targets["1"]) - math.degrees(math.atan2(1.5, 1.0))) < 1e-9
    assert abs(math.degrees(targets["2"]) - (math.degrees(math.atan2(1.5, -2.0)) - 90)) < 1e-9


def test_fleet_run_streams_to_every_belt(tmp_path, capsys):
    from flyingbelt.cli import main

    with SimFleet(2, lockstep=True, directory=tmp_path / "f") as fleet, \
            fleet.client() as coord:
        assert all(r.ok for r in coord.home(["1", "2"]))
        text = "\n".join([
            "[broker]", f"port = {fleet.files.port}",
            f'secrets = "{fleet.dir / "secrets.toml"}"',
            '[[belt]]\nid = "1"\nx_m = 0.0\ny_m = 0.0',
            '[[belt]]\nid = "2"\nx_m = 1.5\ny_m = 0.0\nidle_deg = 45.0',
            '[[camera]]\nid = "c"\nx_m = 0.75\ny_m = 0.0\nwidth = 320\nheight = 240\nf_px = 75',
        ]) + "\n"
        (tmp_path / "inst.toml").write_text(text)
        rc = main(["fleet", "run", "--installation", str(tmp_path / "inst.toml"),
                   "--duration", "1.0"])
        assert rc == 0
        assert "targets sent" in capsys.readouterr().out
        st = {b: coord.command(b, "STATUS") for b in ("1", "2")}
        assert all("frames=0" not in s for s in st.values())
        # nobody on the floor: each belt is sent its own idle angle
        assert "target=0 " in st["1"] and "target=1250 " in st["2"]
        assert coord.status.get("1", {}).get("online") is True
