"""paho-mqtt clients for the fleet: the broker URL, credentials, TLS, back-off, the last will."""

from __future__ import annotations

import threading
import uuid
from dataclasses import dataclass
from urllib.parse import urlparse

import paho.mqtt.client as mqtt

RECONNECT_MIN_S, RECONNECT_MAX_S = 0.1, 2.0  # paho's back-off doubles between these
# A peer that stops answering (a hung process, a cut cable) is dropped after 1.5 × this; a
# process that dies closes its socket and is seen at once. Short keep-alives disconnect healthy
# clients on a busy computer whose network thread is late.
KEEPALIVE_S = 5


@dataclass(frozen=True)
class BrokerURL:
    host: str
    port: int
    tls: bool

    @classmethod
    def parse(cls, url: str) -> BrokerURL:
        u = urlparse(url if "://" in url else f"mqtt://{url}")
        if u.scheme not in ("mqtt", "mqtts") or not u.hostname:
            raise ValueError(f"broker URL must be mqtt://HOST:PORT or mqtts://HOST:PORT, "
                             f"got {url!r}")
        tls = u.scheme == "mqtts"
        return cls(u.hostname, u.port or (8883 if tls else 1883), tls)


def make_client(url: str, user: str, password: str, client_id: str = "",
                cafile: str = "", will: tuple[str, bytes] | None = None) -> mqtt.Client:
    """A client, not yet connected; ``will`` = (topic, payload), retained at QoS 1."""
    b = BrokerURL.parse(url)
    c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2,
                    client_id=client_id or f"{user}-{uuid.uuid4().hex[:8]}",
                    clean_session=True, protocol=mqtt.MQTTv311)
    c.username_pw_set(user, password)
    if b.tls:
        c.tls_set(ca_certs=cafile or None)
    if will is not None:
        c.will_set(will[0], will[1], qos=1, retain=True)
    c.reconnect_delay_set(RECONNECT_MIN_S, RECONNECT_MAX_S)
    c._fb_url = b  # where connect() goes
    return c


def connect(c: mqtt.Client, timeout_s: float = 5.0, keepalive_s: int = KEEPALIVE_S) -> None:
    """Connect and start paho's network thread; raise if the broker refuses (wrong password,
    no such user) or does not answer."""
    done = threading.Event()
    result: list = []

    def on_connect(client, userdata, flags, reason, props=None):
        result.append(reason)
        done.set()

    prev = c.on_connect
    c.on_connect = on_connect
    b = c._fb_url
    try:
        c.connect(b.host, b.port, keepalive=keepalive_s)
    except OSError as e:
        raise ConnectionError(f"cannot reach the broker at {b.host}:{b.port}: {e}") from None
    c.loop_start()
    ok = done.wait(timeout_s)
    c.on_connect = prev
    if not ok or result[0].is_failure:
        c.loop_stop()
        c.disconnect()
        why = "no answer" if not ok else str(result[0])
        raise ConnectionError(f"the broker at {b.host}:{b.port} refused the connection: {why}")
    if prev is not None:
        prev(c, None, None, result[0], None)


def subscribe(c: mqtt.Client, topics: list[tuple[str, int]], timeout_s: float = 5.0) -> None:
    """Subscribe and wait for the broker's SUBACK (until then, messages are not routed to us);
    raise if it refuses a topic or does not answer."""
    cv = threading.Condition()
    acks: dict[int, list] = {}  # by message id: the SUBACK may come before subscribe() returns

    def on_subscribe(client, userdata, mid, reason_codes, props=None):
        with cv:
            acks[mid] = list(reason_codes)
            cv.notify_all()

    prev = c.on_subscribe
    c.on_subscribe = on_subscribe
    try:
        rc, mid = c.subscribe(topics)
        if rc != mqtt.MQTT_ERR_SUCCESS:
            raise ConnectionError(f"cannot subscribe: {mqtt.error_string(rc)}")
        with cv:
            if not cv.wait_for(lambda: mid in acks, timeout_s):
                raise ConnectionError(f"the broker did not confirm the subscriptions within "
                                      f"{timeout_s:g} s")
    finally:
        c.on_subscribe = prev
    refused = [t for (t, _), r in zip(topics, acks[mid], strict=False) if r.is_failure]
    if refused:
        raise ConnectionError(f"the broker refused the subscriptions to {', '.join(refused)}")


def start(c: mqtt.Client, keepalive_s: int = KEEPALIVE_S) -> None:
    """Connect in the background and keep reconnecting (an agent must survive a broker that
    is down when it starts)."""
    b = c._fb_url
    c.connect_async(b.host, b.port, keepalive=keepalive_s)
    c.loop_start()
