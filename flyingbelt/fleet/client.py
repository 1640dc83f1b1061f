"""``FleetClient``: commands to belts over the broker, each waited for by its ack; every belt's
retained status. Used by the coordinator and the ``fleet`` tools."""

from __future__ import annotations

import contextlib
import json
import threading
import time
import uuid
from dataclasses import dataclass

from flyingbelt.device.protocol import upload_lines
from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.installation import Installation
from flyingbelt.fleet.mqtt import connect, make_client, subscribe
from flyingbelt.shaping.coeffs import crc32_of_taps

BOARD_TICK_US, BOARD_MAX_TAPS = 10000, 4096  # firmware/PROTOCOL.md


@dataclass(frozen=True)
class Result:
    belt: str
    ok: bool
    detail: str


class FleetClient:
    def __init__(self, inst: Installation, user: str = "coordinator", password: str | None = None,
                 url: str | None = None, cafile: str = "",
                 coordinator_status: bool = False) -> None:
        self.inst = inst
        self.root = inst.broker.root
        self.url = url or inst.broker.url
        self.name = f"{user}-{uuid.uuid4().hex[:6]}"
        self.coordinator_topic = f"{self.root}/coordinator/status" if coordinator_status else ""
        will = (self.coordinator_topic, json.dumps({"online": False}).encode()) \
            if coordinator_status else None
        self.client = make_client(self.url, user,
                                  password if password is not None else inst.password(user),
                                  client_id=self.name, cafile=cafile or inst.broker.cafile,
                                  will=will)
        self.client.on_message = self._on_message
        self.status: dict[str, dict] = {}
        self._status_cv = threading.Condition()
        self._acks: dict[str, str] = {}
        self._waiting: dict[str, threading.Event] = {}
        self._lock = threading.Lock()
        self._n = 0

    def connect(self, timeout_s: float = 5.0) -> FleetClient:
        connect(self.client, timeout_s)
        subscribe(self.client, [(f"{self.root}/belt/+/ack", 1),
                                (f"{self.root}/belt/+/status", 1)], timeout_s)
        if self.coordinator_topic:
            doc = {"online": True, "name": self.name, "t": round(time.time(), 3)}
            self.client.publish(self.coordinator_topic, json.dumps(doc), 1, retain=True)
        return self

    def close(self) -> None:
        if self.coordinator_topic:
            doc = {"online": False, "reason": "coordinator stopped"}
            with contextlib.suppress(RuntimeError, ValueError):  # the broker went away
                self.client.publish(self.coordinator_topic, json.dumps(doc), 1,
                                    retain=True).wait_for_publish(2)
        self.client.disconnect()
        self.client.loop_stop()

    def __enter__(self) -> FleetClient:
        return self.connect()

    def __exit__(self, *exc) -> None:
        self.close()

    def _on_message(self, client, userdata, msg) -> None:
        try:
            belt, leaf = tp.belt_of(msg.topic, self.root)
        except ValueError:
            return
        if leaf == "status":
            try:
                doc = json.loads(msg.payload)
            except ValueError:
                doc = {"online": False, "reason": "unreadable status"}
            with self._status_cv:
                self.status[belt] = doc
                self._status_cv.notify_all()
        elif leaf == "ack":
            req, _, reply = msg.payload.decode("ascii", "replace").partition(" ")
            with self._lock:
                if req in self._waiting:
                    self._acks[req] = reply
                    self._waiting[req].set()

    def wait_status(self, belts: list[str], timeout_s: float = 2.0) -> dict[str, dict]:
        """The retained status of each of ``belts``, waiting up to ``timeout_s`` for those not
        yet seen (the broker sends them one by one after the subscription); belts never seen
        are missing from the result."""
        with self._status_cv:
            self._status_cv.wait_for(lambda: all(b in self.status for b in belts), timeout_s)
            return {b: self.status[b] for b in belts if b in self.status}

    def _next_req(self) -> str:
        with self._lock:
            self._n += 1
            return f"{self.name}:{self._n}"

    def send(self, belt: str, fields: tuple, leaf: str = "cmd") -> tuple[str, threading.Event]:
        """Publish one command line (QoS 1); returns its request id and the ack's event."""
        req = self._next_req()
        ev = threading.Event()
        with self._lock:
            self._waiting[req] = ev
        self.client.publish(tp.topic(belt, leaf, self.root), tp.encode_command(req, *fields), 1)
        return req, ev

    def result(self, req: str, ev: threading.Event, timeout_s: float) -> str | None:
        ok = ev.wait(timeout_s)
        with self._lock:
            self._waiting.pop(req, None)
            return self._acks.pop(req, None) if ok else None

    def command(self, belt: str, *fields, timeout_s: float = 5.0, leaf: str = "cmd") -> str:
        """One command, its ack's reply line; ``TimeoutError`` without an ack."""
        req, ev = self.send(belt, fields, leaf)
        reply = self.result(req, ev, timeout_s)
        if reply is None:
            raise TimeoutError(f"belt {belt}: no ack for {fields[0]} within {timeout_s:g} s")
        return reply

    def broadcast(self, belts: list[str], *fields, timeout_s: float = 5.0) -> list[Result]:
        """The same command to several belts at once; one result per belt."""
        sent = [(b, *self.send(b, fields)) for b in belts]
        out = []
        for b, req, ev in sent:
            reply = self.result(req, ev, timeout_s)
            out.append(Result(b, reply is not None and reply.startswith("OK"),
                              reply or f"no ack within {timeout_s:g} s (offline?)"))
        return out

    def home(self, belts: list[str], timeout_s: float = 60.0) -> list[Result]:
        """HOME each belt, then wait until each reports IDLE (homed) or the timeout."""
        first = {r.belt: r for r in self.broadcast(belts, "HOME")}
        out, deadline = [], time.monotonic() + timeout_s
        for b in belts:
            if not first[b].ok:
                out.append(first[b])
                continue
            state = "HOMING"
            while time.monotonic() < deadline:
                st = self.command(b, "STATUS")
                state = dict(f.split("=", 1) for f in st.split("*")[0].split()[2:]
                             if "=" in f).get("state", "?")
                if state != "HOMING":
                    break
                time.sleep(0.2)
            out.append(Result(b, state == "IDLE", f"state {state}"))
        return out

    def upload(self, shaper, belt: str, timeout_s: float = 5.0) -> Result:
        """The serial upload line by line, each acknowledged; then the board's STATUS must
        report the shaper's CRC and length. A shaper the board cannot run is refused before
        anything is sent."""
        if round(shaper.ts_s * 1e6) != BOARD_TICK_US or shaper.n > BOARD_MAX_TAPS:
            return Result(belt, False, f"the board runs {BOARD_MAX_TAPS} taps at most at Ts = "
                                       f"{BOARD_TICK_US / 1e3:g} ms; this shaper has {shaper.n} "
                                       f"taps at Ts = {shaper.ts_s * 1e3:g} ms (redesign it: "
                                       "flyingbelt design --ts 0.01)")
        st = self.wait_status([belt]).get(belt)
        if st is None:
            return Result(belt, False, "offline (never seen on the broker)")
        if st is not None and not st.get("online"):  # (a missing board answers ERR 23 itself)
            return Result(belt, False, f"offline ({st.get('reason', 'agent offline')})")
        for text in upload_lines(shaper.taps, shaper.ts_s):
            fields = tuple(text.decode("ascii").rstrip("\n").split("*")[0].split(" "))
            try:
                reply = self.command(belt, *fields, timeout_s=timeout_s)
            except TimeoutError as e:
                return Result(belt, False, str(e))
            if not reply.startswith("OK"):
                return Result(belt, False, f"{fields[0]} refused: {reply.split('*')[0]}")
        st = self.command(belt, "STATUS", timeout_s=timeout_s)
        kv = dict(f.split("=", 1) for f in st.split("*")[0].split()[2:] if "=" in f)
        crc = crc32_of_taps(shaper.taps)
        if int(kv.get("crc", "0"), 16) != crc or int(kv.get("taps", -1)) != shaper.n:
            return Result(belt, False, f"not verified: board has crc {kv.get('crc')} and "
                                       f"{kv.get('taps')} taps, expected {crc:08x}, {shaper.n}")
        return Result(belt, True, f"verified crc32 {crc:08x}, {shaper.n} taps")

    def update_firmware(self, belt: str, image: bytes, version: str, window: int = 8,
                        timeout_s: float = 5.0, boot_s: float = 20.0) -> Result:
        """Over the air (firmware/MQTT.md): OB, the chunks with up to ``window`` in flight, OE
        (the board checks the SHA-256), OR (the board restarts into the new image, on trial),
        then, once the trial answers ``OS`` with the new version (within ``boot_s``), OV."""
        from collections import deque

        from flyingbelt.fleet.ota import ota_lines, parse_os

        def fields(text: str) -> tuple:
            return tuple(text.split("*")[0].split(" "))

        lines = ota_lines(image, version)
        inflight: deque = deque()
        try:
            for k, text in enumerate(lines):
                inflight.append((fields(text)[0], *self.send(belt, fields(text), "ota")))
                last = k == len(lines) - 1
                while inflight and (len(inflight) >= window or last or k == 0):
                    name, req, ev = inflight.popleft()
                    reply = self.result(req, ev, timeout_s)
                    if reply is None or not reply.startswith("OK"):
                        return Result(belt, False, f"{name}: {reply or 'no ack'}".split("*")[0])
            boot = self.command(belt, "OR", timeout_s=timeout_s, leaf="ota")
            if not boot.startswith("OK"):
                return Result(belt, False, boot.split("*")[0])
            deadline, seen = time.monotonic() + boot_s, None
            while time.monotonic() < deadline:  # the board restarts; its agent reconnects
                with contextlib.suppress(TimeoutError):
                    seen = parse_os(self.command(belt, "OS", timeout_s=timeout_s, leaf="ota"))
                if seen is not None:
                    break
                time.sleep(0.2)
            if seen is None:
                return Result(belt, False, f"the new image did not answer within {boot_s:g} s "
                                           "(the board rolls it back at its next reset)")
            if seen["version"] != version or seen["boot"] != "trial":
                return Result(belt, False, f"the new image did not start: running "
                                           f"{seen['version']} ({seen['boot']})")
            ok = self.command(belt, "OV", timeout_s=timeout_s, leaf="ota")
        except TimeoutError as e:
            return Result(belt, False, str(e))
        if not ok.startswith("OK"):
            return Result(belt, False, ok.split("*")[0])
        return Result(belt, True, f"running {version}, validated ({len(image)} bytes)")
