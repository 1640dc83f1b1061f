"""The broker killed mid-run and restarted: the belts idle on their own meanwhile, the agents
reconnect within 5 s, nothing stale reaches a board afterwards and no burst either."""

import math
import socket
import time

import numpy as np
from waiting import wait_for

from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.agent import MAX_AGE_S, QUEUE_TARGETS
from flyingbelt.fleet.coordinator import TargetStreamer
from flyingbelt.fleet.sim import SimFleet


def test_broker_restart_idles_reconnects_and_resumes_without_stale_targets(tmp_path):
    belts = ["1", "2"]
    with SimFleet(2, directory=tmp_path, silence_s=1.0) as fleet:
        agents = {a.belt.id: a for a in fleet.agent.belts}
        coord = fleet.client().connect()
        homed = coord.home(belts, timeout_s=40)
        assert all(r.ok for r in homed), homed
        streamer = TargetStreamer(coord.client, belts).start()
        streamer.set("1", math.radians(30.0))
        streamer.set("2", math.radians(-40.0))
        assert wait_for(lambda: all(a.board_status.get("state") == "RUN"
                                    for a in agents.values()), 30)

        t_kill = time.time()
        fleet.broker.stop(kill=True)
        # no targets for silence_s: every board returns to its idle angle by itself
        assert wait_for(lambda: all(a.board_status.get("state") == "IDLE"
                                    for a in agents.values()), 30)
        assert not any(a.connected.is_set() for a in agents.values())
        streamer.set("1", None)  # the coordinator pauses; its frames would be refused now
        streamer.set("2", None)
        t_restart = time.time()
        fleet.broker.start()
        assert wait_for(lambda: all(a.connected.is_set() for a in agents.values()), 5.0)
        reconnect_s = time.time() - t_restart
        assert reconnect_s < 5.0
        for a in agents.values():  # Nagle off on the new sockets too (small frames at once)
            assert a.client.socket().getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY)

        # frames stamped during the outage, delivered now (what a queue would replay): newer
        # than anything forwarded, but late
        stale0, fwd0 = agents["1"].count.stale, agents["1"].count.forwarded
        for k in range(50):
            stamp = int((t_kill + 0.1 + 0.01 * k) * 1e6)
            coord.client.publish(tp.topic("1", "target"), tp.encode_target(stamp, 10 + k, 170.0))
        assert wait_for(lambda: agents["1"].count.stale >= stale0 + 50, 30)
        assert agents["1"].count.stale == stale0 + 50
        assert agents["1"].count.forwarded == fwd0
        assert agents["1"].board_status.get("state") == "IDLE"

        streamer.set("1", math.radians(30.0))
        streamer.set("2", math.radians(-40.0))
        assert wait_for(lambda: all(a.board_status.get("state") == "RUN"
                                    for a in agents.values()), 30)
        # a fresh frame published six times: the board gets it once at most
        dup = int(time.time() * 1e6)
        for _ in range(6):
            coord.client.publish(tp.topic("2", "target"), tp.encode_target(dup, 5, 0.0))
        time.sleep(1.0)
        streamer.stop()
        for a in agents.values():
            sent = np.array([s for s, _ in a.count.acks])
            acked = np.array([r for _, r in a.count.acks])
            after = acked > t_restart
            assert after.sum() > 50, "the belt did not resume"
            # nothing sent while the broker was down reached the board after it came back
            assert not np.any((sent[after] > t_kill - 0.3) & (sent[after] < t_restart)), a.belt.id
            # no frame older than MAX_AGE_S went to the board (plus the board's reply time)
            assert np.max(acked[after] - sent[after]) < MAX_AGE_S + 0.2
            # no burst: an outage replayed would put ~200 frames into 0.1 s. At most what a
            # stall lets pile up: frames younger than MAX_AGE_S, the window's own, four queued
            t = np.sort(acked[after])
            per_window = np.searchsorted(t, t + 0.1) - np.arange(t.size)
            assert per_window.max() <= 100 * (0.1 + MAX_AGE_S) + QUEUE_TARGETS, per_window.max()
        assert sum(abs(snt - dup * 1e-6) < 1e-7 for snt, _ in agents["2"].count.acks) <= 1
        coord.close()
