"""Nobody is told "connected" before the broker routes their topics to them: a command
published in between would reach nobody and never be acknowledged."""

import threading
from types import SimpleNamespace

import pytest

from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.agent import BeltAgent
from flyingbelt.fleet.installation import Belt
from flyingbelt.fleet.mqtt import connect, make_client, subscribe
from flyingbelt.fleet.sim import SimFleet

GRANTED, REFUSED = SimpleNamespace(is_failure=False), SimpleNamespace(is_failure=True)


class RecordingClient:
    def __init__(self):
        self.subscribed, self.published = [], []

    def subscribe(self, topics):
        self.subscribed.append(topics)
        return 0, 41 + len(self.subscribed)

    def publish(self, topic, payload, qos=0, retain=False):
        self.published.append(topic)


def test_the_agent_is_connected_only_once_its_subscriptions_are_granted():
    agent = BeltAgent(Belt("7", 0.0, 0.0, 0.0), "loopback", "pw")
    agent.client = c = RecordingClient()
    agent._on_connect(c, None, None, GRANTED)
    assert [t for t, _ in c.subscribed[0]] == [tp.topic("7", leaf) for leaf in
                                               ("target", "cmd", "ota")]
    assert not agent.connected.is_set() and not c.published
    agent._on_subscribe(c, None, 999, [GRANTED] * 3)          # another subscription's SUBACK
    assert not agent.connected.is_set()
    agent._on_subscribe(c, None, 42, [GRANTED, REFUSED, GRANTED])  # the broker refused one
    assert not agent.connected.is_set()
    agent._on_connect(c, None, None, GRANTED)                  # a reconnect: subscribes again
    agent._on_subscribe(c, None, 43, [GRANTED] * 3)
    assert agent.connected.is_set() and c.published == [tp.topic("7", "status")]


def test_after_subscribe_returns_a_message_published_at_once_arrives(tmp_path):
    # (mosquitto grants a v3.1.1 subscription its ACL denies and filters what it delivers, so
    # the refusal path cannot be shown with it; the belt-to-belt ACL is in the security tests)
    got = threading.Event()
    with SimFleet(n_belts=1, directory=tmp_path, agents=False) as fleet:
        board = make_client(fleet.url, "belt-1", fleet.password("belt-1"))
        coord = make_client(fleet.url, "coordinator", fleet.password("coordinator"))
        board.on_message = lambda client, userdata, msg: got.set()
        connect(board)
        connect(coord)
        try:
            subscribe(board, [(tp.topic("1", "cmd"), 1)])
            coord.publish(tp.topic("1", "cmd"), tp.encode_command("r:1", "STOP"), 1)
            assert got.wait(10.0)
        finally:
            for c in (board, coord):
                c.disconnect()
                c.loop_stop()


def test_a_status_that_arrives_late_is_waited_for(tmp_path):
    import json

    from flyingbelt.fleet.client import FleetClient

    with SimFleet(n_belts=2, directory=tmp_path, agents=False) as fleet:
        agent = make_client(fleet.url, "belt-1", fleet.password("belt-1"))
        connect(agent)
        other = make_client(fleet.url, "belt-2", fleet.password("belt-2"))
        connect(other)
        late = threading.Timer(0.5, lambda: agent.publish(
            tp.topic("1", "status"), json.dumps({"online": True}), 1, retain=True))
        later = threading.Timer(1.5, lambda: other.publish(
            tp.topic("2", "status"), json.dumps({"online": False}), 1, retain=True))
        try:
            with FleetClient(fleet.inst, "viewer", fleet.password("viewer"), fleet.url) as c:
                late.start()
                assert c.wait_status(["1"], 10.0) == {"1": {"online": True}}
                assert c.wait_status(["1", "2"], 0.2) == {"1": {"online": True}}  # 2: not yet
                later.start()  # one status there, the other still to come: both waited for
                assert c.wait_status(["1", "2"], 10.0) == {"1": {"online": True},
                                                           "2": {"online": False}}
        finally:
            late.cancel()
            later.cancel()
            for client in (agent, other):
                client.disconnect()
                client.loop_stop()


class SubackClient:
    """paho's side of subscribe(): the SUBACK (its reason codes) arrives before subscribe()
    returns, or never."""

    def __init__(self, codes):
        self.codes, self.on_subscribe = codes, None

    def subscribe(self, topics):
        if self.codes is not None:
            self.on_subscribe(self, None, 5, self.codes)
        return 0, 5


def test_subscribe_raises_naming_each_refused_topic_and_a_missing_suback():
    topics = [("a/cmd", 1), ("b/cmd", 1), ("c/cmd", 1)]
    subscribe(SubackClient([GRANTED] * 3), topics)
    with pytest.raises(ConnectionError, match=r"subscriptions to a/cmd, c/cmd$"):
        subscribe(SubackClient([REFUSED, GRANTED, REFUSED]), topics)
    with pytest.raises(ConnectionError, match="did not confirm"):
        subscribe(SubackClient(None), topics, timeout_s=0.2)
