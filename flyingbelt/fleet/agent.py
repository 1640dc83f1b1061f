"""The belt agent: one board ↔ the broker (firmware/MQTT.md).

Each belt has its own MQTT connection (its own credentials and last will) and its own worker
thread for the board: commands first, then the waiting targets, then a STATUS every second.
paho's network thread checks every payload; a target that finds the board free and nothing
waiting goes to the board straight from there (no thread hand-over), everything else is
queued for the worker. One lock serialises the board's link. A refused payload is logged
and counted, never sent on.

    agent = Agent(url, [BeltAgent(belt, port, password), ...]).start()
"""

from __future__ import annotations

import collections
import contextlib
import json
import logging
import math
import threading
import time
from dataclasses import dataclass, field

from flyingbelt.device import DeviceError
from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.board import BoardLink, LoopbackBoard
from flyingbelt.fleet.installation import Belt
from flyingbelt.fleet.mqtt import make_client, start
from flyingbelt.fleet.nodelay import no_nagle
from flyingbelt.fleet.ota import OTA_COMMANDS, parse_os

log = logging.getLogger("flyingbelt.agent")

MAX_AGE_S = 0.25        # a target older than this (after the clock offset) is stale
QUEUE_TARGETS = 4       # targets waiting for the board; a fifth replaces the oldest
STATUS_PERIOD_S = 1.0
UPLOAD_IDLE_S = 10.0    # an upload owner silent this long loses the upload
UPLOAD = ("UB", "UC", "UE")


class ClockOffset:
    """The smallest (receive − send) time over the last 30 seconds that had traffic, in 1 s
    buckets: the clock offset between sender and agent plus the fastest delivery (clocks need
    not be synchronised). Kept across outages: what arrives late after a reconnect is judged
    against the offset measured before it."""

    def __init__(self, window_s: int = 30) -> None:
        self.buckets: collections.deque[tuple[int, float]] = collections.deque(maxlen=window_s)
        self._min = math.inf  # of the buckets; recomputed only when a bucket drops out

    def update(self, now_s: float, delta_s: float) -> float:
        sec = int(now_s)
        if self.buckets and self.buckets[-1][0] == sec:
            if delta_s < self.buckets[-1][1]:
                self.buckets[-1] = (sec, delta_s)
                self._min = min(self._min, delta_s)
        else:
            self.buckets.append((sec, delta_s))
            self._min = min(d for _, d in self.buckets)
        return self._min

    def reset(self) -> None:
        self.buckets.clear()
        self._min = math.inf


@dataclass
class Counters:
    forwarded: int = 0        # targets the board accepted
    refused: int = 0          # payloads refused by the agent
    stale: int = 0            # targets dropped as late or out of order
    superseded: int = 0       # targets replaced by a newer one before the board got them
    board_errors: int = 0     # ERR replies of the board to forwarded lines
    broker_reconnects: int = 0
    board_reconnects: int = 0
    acks: collections.deque = field(  # (sent, the board's OK T) [s, UNIX time], the latest
        default_factory=lambda: collections.deque(maxlen=500_000))
    arrived: collections.deque = field(  # when each of ``acks`` reached the agent [UNIX s]
        default_factory=lambda: collections.deque(maxlen=500_000))

    @property
    def latencies_s(self) -> list[float]:
        return [b - a for a, b in self.acks]


class BeltAgent:
    def __init__(self, belt: Belt, port: str, password: str, silence_s: float = 2.0,
                 root: str = tp.ROOT, timeout_s: float = 1.0, keep_latencies: bool = True) -> None:
        self.belt, self.port, self.password = belt, port, password
        self.silence_s, self.root = silence_s, root
        self.board = LoopbackBoard() if port == "loopback" else BoardLink(port, timeout_s)
        self.ota: dict[str, str] | None = None  # the board's OS reply (None: no OTA)
        self.count = Counters()
        self.keep_latencies = keep_latencies
        self.refusals: list[tuple[str, int, str]] = []  # (leaf, code, message), for tests
        self.client = None
        self.connected = threading.Event()  # connected and subscribed
        self._sub_mid = -1
        self._cv = threading.Condition()
        self._io = threading.Lock()  # held while talking to the board
        self._targets: collections.deque[tuple[tp.Target, float, float]] = collections.deque()
        self._commands: collections.deque[tuple[str, str, str]] = collections.deque()
        self._last_t_us = 0
        self._behind_since: float | None = None
        self._offset = ClockOffset()
        self._upload_owner: tuple[str, float] | None = None
        self._ota_owner: tuple[str, float] | None = None  # an OTA update in progress: whose
        self._status: dict[str, str] = {}
        self._homed = False
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._next_open = 0.0
        self._open_delay = 0.1
        self._sub_mid = -1

    # -- topics --------------------------------------------------------------------------------
    def topic(self, leaf: str) -> str:
        return tp.topic(self.belt.id, leaf, self.root)

    def _will(self) -> bytes:
        return json.dumps({"online": False, "belt": self.belt.id,
                           "reason": "agent lost"}).encode()

    # -- MQTT side (paho's thread) ---------------------------------------------------------
    def connect(self, url: str, cafile: str = "") -> None:
        self.client = make_client(url, self.belt.user, self.password,
                                  client_id=f"agent-{self.belt.id}", cafile=cafile,
                                  will=(self.topic("status"), self._will()))
        self.client.on_connect = self._on_connect
        self.client.on_disconnect = self._on_disconnect
        self.client.on_subscribe = self._on_subscribe
        self.client.on_message = self._on_message
        no_nagle(self.client)
        start(self.client)

    def _on_connect(self, client, userdata, flags, reason, props=None) -> None:
        if reason.is_failure:
            log.error("belt %s: the broker refused the agent: %s", self.belt.id, reason)
            return
        self.count.broker_reconnects += 1  # connections so far; reported minus the first
        _, self._sub_mid = client.subscribe([(self.topic("target"), 0), (self.topic("cmd"), 1),
                                             (self.topic("ota"), 1)])

    def _on_subscribe(self, client, userdata, mid, reason_codes, props=None) -> None:
        # connected only once the broker has the subscriptions: a command published before
        # that would be routed to nobody and never acknowledged
        if mid != self._sub_mid:
            return
        refused = [str(r) for r in reason_codes if r.is_failure]
        if refused:
            log.error("belt %s: the broker refused the agent's subscriptions: %s",
                      self.belt.id, ", ".join(refused))
            return
        self.connected.set()
        self._publish_status()

    def _on_disconnect(self, client, userdata, flags, reason, props=None) -> None:
        self.connected.clear()
        with self._cv:  # nothing received before the outage is sent after it
            self.count.stale += len(self._targets)
            self._targets.clear()
        if self._stop.is_set():  # our own disconnect(): nothing lost, no reconnect
            log.info("belt %s: disconnected from the broker (agent stopped)", self.belt.id)
            return
        log.warning("belt %s: broker connection lost (%s); reconnecting", self.belt.id, reason)

    def _refuse(self, leaf: str, payload: bytes, err: tp.PayloadError) -> None:
        self.count.refused += 1
        self.refusals.append((leaf, err.code, str(err)))
        log.warning("belt %s: refused %s payload (%d bytes): ERR %d %s: %s", self.belt.id,
                    leaf, len(payload), err.code, tp.NAMES[err.code], err)
        req = tp.request_id(payload)
        if leaf != "target" and req != "-":
            self.client.publish(self.topic("ack"), tp.refusal(req, err.code, "-", str(err)), 1)

    def _on_message(self, client, userdata, msg) -> None:
        leaf = msg.topic.rsplit("/", 1)[-1]
        try:
            if leaf == "target":
                self._on_target(tp.parse_target(msg.payload))
            elif leaf == "cmd":
                c = tp.parse_command(msg.payload)
                self._queue(c.req, c.name, c.line)
            elif leaf == "ota":
                req, rest = tp.parse_request(msg.payload)
                fields = tp.checked_line(rest)
                if fields[0] not in OTA_COMMANDS:
                    raise tp.PayloadError(tp.E_NOT_ALLOWED, f"{fields[0][:8]!r} is not an "
                                                            "OTA command")
                self._queue(req, fields[0], rest)
        except tp.PayloadError as e:
            self._refuse(leaf, msg.payload, e)
        except Exception as e:  # never let one payload kill paho's network thread
            self._refuse(leaf, msg.payload, tp.PayloadError(tp.E_PAYLOAD, f"unreadable: {e!r}"))

    def _on_target(self, t: tp.Target) -> None:
        now = time.time()
        delta = now - t.t_us * 1e-6
        with self._cv:
            if t.t_us <= self._last_t_us:  # out of order, a duplicate, a replay
                self.count.stale += 1
                if self._behind_since is None:
                    self._behind_since = now
                if now - self._behind_since < 2 * self.silence_s:
                    return
                # only "old" frames for twice the silence (the belt idled meanwhile): the
                # sender's clock stepped back; start again from its new time
                log.warning("belt %s: the sender's clock went back %.1f s; following it",
                            self.belt.id, (self._last_t_us - t.t_us) * 1e-6)
                self._offset.reset()
            self._behind_since = None
            offset = self._offset.update(now, delta)
            if delta - offset > MAX_AGE_S:
                self.count.stale += 1
                return
            self._last_t_us = t.t_us
            sent_mono = time.monotonic() - (delta - offset)
            direct = not self._commands and not self._targets and self.board.is_open \
                and self._io.acquire(blocking=False)
            if not direct:
                if len(self._targets) >= QUEUE_TARGETS:
                    self._targets.popleft()
                    self.count.superseded += 1
                self._targets.append((t, sent_mono, now))
                self._cv.notify()
                return
        try:  # the board is free: straight on from this thread, no hand-over (one belt's
            self._do_target(t, sent_mono, now)  # connection, so only this belt waits for it)
        except DeviceError as e:
            log.warning("belt %s: board lost: %s", self.belt.id, e)
        finally:
            self._io.release()

    def _queue(self, req: str, name: str, text: str) -> None:
        with self._cv:
            self._commands.append((req, name, text))
            self._cv.notify()

    # -- board side (the worker thread) ----------------------------------------------------
    def start(self) -> BeltAgent:
        self._thread = threading.Thread(target=self._run, name=f"belt-{self.belt.id}",
                                        daemon=True)
        self._thread.start()
        return self

    def stop(self, publish_offline: bool = True) -> None:
        self._stop.set()
        with self._cv:
            self._cv.notify()
        if self._thread is not None:
            self._thread.join(timeout=5)
        if self.client is not None:
            if publish_offline and self.connected.is_set():
                doc = {"online": False, "belt": self.belt.id, "reason": "agent stopped"}
                with contextlib.suppress(RuntimeError, ValueError):  # the broker went away
                    self.client.publish(self.topic("status"), json.dumps(doc), 1,
                                        retain=True).wait_for_publish(2)
            self.client.disconnect()
            self.client.loop_stop()
        self.board.close()

    def _ensure_board(self) -> bool:
        if self.board.is_open:
            return True
        if time.monotonic() < self._next_open:
            return False
        try:
            self.board.open()
            reply = self.board.exchange(tp.line("IDLE", f"{math.degrees(self.belt.idle_rad):.3f}",
                                                f"{self.silence_s:.3f}"))
            if not reply.startswith("OK"):
                log.error("belt %s: the board refused the idle setting: %s", self.belt.id, reply)
            self._status = self.board.status()
            self._probe_ota()
            self._homed = self._status.get("state") in ("IDLE", "RUN")
            self.count.board_reconnects += 1
            self._open_delay = 0.1
            log.info("belt %s: board on %s: %s", self.belt.id, self.port, self._status.get("fw"))
            self._publish_status()
            return True
        except (DeviceError, OSError, ValueError) as e:
            self.board.close()
            self._next_open = time.monotonic() + self._open_delay
            self._open_delay = min(2.0 * self._open_delay, 2.0)  # back-off
            log.warning("belt %s: board on %s unreachable: %s", self.belt.id, self.port, e)
            return False

    def _probe_ota(self) -> None:
        """Does the firmware update over the air? Its ``OS`` answer (the running image, a
        trial) or ``ERR 3`` from a firmware without it."""
        self.ota = parse_os(self.board.exchange(tp.line("OS")))

    def _ota_owner_check(self, req: str, name: str, reply: str | None = None) -> str | None:
        """One requester's update at a time (as for UB/UC/UE): before forwarding (``reply``
        None) the refusal for another requester's line; after it, the owner updated."""
        owner, now = req.rsplit(":", 1)[0], time.monotonic()
        if reply is None:
            held = self._ota_owner
            if name == "OS" or held is None or held[0] == owner or now - held[1] > UPLOAD_IDLE_S:
                return None
            return tp.line("ERR", tp.E_BUSY_UPLOAD, tp.NAMES[tp.E_BUSY_UPLOAD], name,
                           "another requester's update is open")
        if name in ("OB", "OC", "OE") and reply.startswith("OK"):
            self._ota_owner = (owner, now)
        elif name in ("OA", "OR", "OV", "OB"):  # (the check let it through: it is the owner's)
            self._ota_owner = None
        return None

    def _do_ota(self, name: str, text: str) -> str:
        """An OTA line to the board verbatim. After OR's OK the board restarts into the new
        slot: the link is reopened (HELLO, IDLE, OS) when the next line needs it."""
        if self.ota is None:
            return tp.line("ERR", tp.E_NOT_ALLOWED, tp.NAMES[tp.E_NOT_ALLOWED], name,
                           "this board's firmware does not update over the air")
        try:
            reply = self.board.exchange(text)
            if name == "OR" and reply.startswith("OK"):
                self.board.close()
            elif name in ("OS", "OV"):  # the image and how it booted, for the status
                self.ota = parse_os(reply if name == "OS" else self.board.exchange(tp.line("OS")))
        except DeviceError as e:  # the board went away (a reset, a power cut): say so at once
            log.warning("belt %s: board lost during %s: %s", self.belt.id, name, e)
            return tp.line("ERR", tp.E_NO_BOARD, tp.NAMES[tp.E_NO_BOARD], name,
                           "the board does not answer")
        return reply

    def _run(self) -> None:
        next_status = time.monotonic() + STATUS_PERIOD_S
        with self._io:
            self._ensure_board()
        while not self._stop.is_set():
            with self._cv:
                if not self._commands and not self._targets:
                    self._cv.wait(timeout=max(0.0, min(0.2, next_status - time.monotonic())))
                cmd = self._commands.popleft() if self._commands else None
                target = None
                if cmd is None and self._targets:
                    target = self._targets.popleft()
            try:
                with self._io:  # the board's link: this thread, or paho's for a free board
                    if cmd is not None:
                        self._do_command(*cmd)
                    elif target is not None:
                        self._do_target(*target)
                    if time.monotonic() >= next_status:
                        next_status = time.monotonic() + STATUS_PERIOD_S
                        if self._ensure_board():
                            self._status = self.board.status()
                        self._publish_status()
            except DeviceError as e:
                log.warning("belt %s: board lost: %s", self.belt.id, e)
                self._publish_status()
            except Exception:  # a bug must not leave the belt without its agent
                log.exception("belt %s: unexpected error; the link is reopened", self.belt.id)
                self.board.close()
                time.sleep(0.1)

    def _do_target(self, t: tp.Target, sent_mono: float, arrived: float) -> None:
        """``sent_mono``: when it was sent, on this computer's monotonic clock (estimated);
        ``arrived``: when it reached this agent [UNIX s]."""
        if time.monotonic() - sent_mono > MAX_AGE_S or not self._ensure_board():
            self.count.stale += 1  # waited too long (a slow or reconnecting board)
            return
        reply = self.board.exchange(t.line)
        if reply.startswith("OK T"):
            self.count.forwarded += 1
            self._homed = True
            if self.keep_latencies:
                self.count.acks.append((t.t_us * 1e-6, time.time()))
                self.count.arrived.append(arrived)
        else:
            self.count.board_errors += 1

    def _upload_check(self, req: str, name: str) -> tp.PayloadError | None:
        owner = req.rsplit(":", 1)[0]
        now = time.monotonic()
        if self._upload_owner is not None and now - self._upload_owner[1] > UPLOAD_IDLE_S:
            self._upload_owner = None
        if self._upload_owner is not None and self._upload_owner[0] != owner:
            return tp.PayloadError(tp.E_BUSY_UPLOAD, "another requester's upload is open")
        return None

    def _do_command(self, req: str, name: str, text: str) -> None:
        if name in UPLOAD and (err := self._upload_check(req, name)) is not None:
            self._refuse("cmd", req.encode(), err)
            return
        if not self._ensure_board():
            reply = tp.line("ERR", tp.E_NO_BOARD, tp.NAMES[tp.E_NO_BOARD], name,
                            "the board does not answer")
        elif name in OTA_COMMANDS:
            refusal = self._ota_owner_check(req, name)
            reply = refusal or self._do_ota(name, text)
            if refusal is None:
                self._ota_owner_check(req, name, reply)
        else:
            reply = self.board.exchange(text)
        ok = reply.startswith("OK")
        if not ok:
            self.count.board_errors += 1
            log.warning("belt %s: %s from %s: %s", self.belt.id, name, req, reply)
        if name in UPLOAD:
            owner = req.rsplit(":", 1)[0]
            self._upload_owner = (owner, time.monotonic()) if ok and name != "UE" else None
        if name == "HOME" and ok:
            self._homed = False
        self.client.publish(self.topic("ack"), f"{req} {reply}".encode("ascii"), 1)
        if name in ("HOME", "STOP", "IDLE", "LIMITS", "UE", "STATUS", "OR", "OV"):
            if self.board.is_open:
                self._status = self.board.status()
                if name == "HOME":
                    self._homed = self._status.get("state") in ("IDLE", "RUN")
            self._publish_status()

    @property
    def board_status(self) -> dict[str, str]:
        """The board's latest STATUS fields (polled every second, broker or not)."""
        return dict(self._status)

    def status_doc(self) -> dict:
        st, c = self._status, self.count
        doc = {"online": True, "belt": self.belt.id, "board": self.board.is_open,
               "state": st.get("state", "?"), "fw": st.get("fw", ""),
               "crc": st.get("crc", "").lower(), "taps": int(st.get("taps", 0) or 0),
               "homed": self._homed or st.get("state") in ("IDLE", "RUN"),
               "pos": int(st.get("pos", 0) or 0), "target": int(st.get("target", 0) or 0),
               "frames": int(st.get("frames", 0) or 0), "gaps": int(st.get("gaps", 0) or 0),
               "errors": int(st.get("errors", 0) or 0), "refused": c.refused,
               "stale": c.stale, "superseded": c.superseded, "forwarded": c.forwarded,
               "broker_reconnects": max(0, c.broker_reconnects - 1),
               "board_reconnects": max(0, c.board_reconnects - 1), "t": round(time.time(), 3)}
        if self.ota is not None:  # the running firmware image and how it booted
            doc["image"], doc["image_boot"] = self.ota["version"], self.ota["boot"]
        return doc

    def _publish_status(self) -> None:
        if self.client is not None and self.connected.is_set():
            self.client.publish(self.topic("status"), json.dumps(self.status_doc()), 1,
                                retain=True)


class Agent:
    """One process serving several boards."""

    def __init__(self, url: str, belts: list[BeltAgent], cafile: str = "") -> None:
        self.url, self.belts, self.cafile = url, belts, cafile

    def start(self) -> Agent:
        for b in self.belts:
            b.start()
            b.connect(self.url, self.cafile)
        return self

    def wait_connected(self, timeout_s: float = 10.0) -> bool:
        deadline = time.monotonic() + timeout_s
        return all(b.connected.wait(max(0.0, deadline - time.monotonic())) for b in self.belts)

    def stop(self) -> None:
        for b in self.belts:
            b.stop()

    def __enter__(self) -> Agent:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
