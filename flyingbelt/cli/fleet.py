"""Many belts: ``agent`` (a board ↔ the broker) and ``fleet broker|simulate|run|status|upload|
home|stop`` (firmware/MQTT.md)."""

from __future__ import annotations

import json
import signal
import threading
import time
from pathlib import Path

from flyingbelt.params import REPO_ROOT

OUT = REPO_ROOT / "out" / "fleet"


def _flash(bid: str) -> Path:
    (OUT / "flash").mkdir(parents=True, exist_ok=True)
    return OUT / "flash" / f"belt{bid}.flash"


def _installation(args):
    from flyingbelt.fleet.installation import load_installation

    return load_installation(args.installation)


def _wait_for_signal() -> None:
    done = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    try:
        while not done.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass


def _percentiles(values) -> dict:
    import numpy as np

    if not values:
        return {"n": 0}
    a = np.asarray(values) * 1e3
    return {"n": int(a.size), "p50_ms": float(np.percentile(a, 50)),
            "p99_ms": float(np.percentile(a, 99)), "max_ms": float(a.max())}


def cmd_agent(args) -> int:
    import logging

    from flyingbelt.device.virtual import VirtualBoard
    from flyingbelt.fleet.agent import Agent, BeltAgent
    from flyingbelt.fleet.installation import Belt

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(message)s")
    inst = _installation(args)
    if len(args.belt) != len(args.port):
        raise ValueError(f"give one --port per --belt (got {len(args.belt)} belts, "
                         f"{len(args.port)} ports)")
    boards, agents = [], []
    for bid, port in zip(args.belt, args.port, strict=True):
        try:
            belt = inst.belt(bid)
        except ValueError:
            belt = Belt(bid, 0.0, 0.0, 0.0, user=f"belt-{bid}")
        if port == "virtual":
            board = VirtualBoard(flash=_flash(bid)).start()
            boards.append(board)
            port = board.port
        agents.append(BeltAgent(belt, port, inst.password(belt.user),
                                args.silence or inst.silence_s, inst.broker.root))
    agent = Agent(args.broker or inst.broker.url, agents, args.cafile or inst.broker.cafile)
    agent.start()
    print(f"agent: {len(agents)} belt(s) on {agent.url}", flush=True)
    try:
        _wait_for_signal()
    finally:
        agent.stop()
        for b in boards:
            b.stop()
        if args.stats:
            doc = {a.belt.id: {**a.status_doc(), "latency": _percentiles(a.count.latencies_s),
                               "latencies_ms": [round(x * 1e3, 3) for x in a.count.latencies_s]}
                   for a in agents}
            Path(args.stats).write_text(json.dumps(doc, indent=1))
    return 0


def cmd_broker(args) -> int:
    from flyingbelt.fleet.broker import BrokerProcess, write_broker

    inst = _installation(args)
    d = Path(args.dir or OUT / ("broker-production" if args.production else "broker"))
    files = write_broker(inst, d, args.port, production=args.production, host=args.host)
    print(f"broker files in {d}: mosquitto.conf, passwd (hashed), acl"
          f"{', ca.crt, server.crt, server.key' if files.tls else ''}; "
          f"passwords in {files.secrets} (mode 0600)")
    if args.production:
        print(f"install: copy {d} to the broker's computer (e.g. /etc/mosquitto/flyingbelt), "
              "fix the paths in mosquitto.conf, `chown mosquitto` passwd, acl and server.key "
              "(mosquitto drops to its own user), then `mosquitto -c mosquitto.conf`; clients "
              "need ca.crt")
        return 0
    if args.no_start:
        print(f"start it with: mosquitto -c {files.config}")
        return 0
    with BrokerProcess(files) as b:
        print(f"mosquitto (pid {b.pid}) on mqtt://127.0.0.1:{files.port}; log {files.log}; "
              "Ctrl-C stops it", flush=True)
        _wait_for_signal()
    return 0


def cmd_simulate(args) -> int:
    import logging

    from flyingbelt.device.virtual import VirtualBoard
    from flyingbelt.fleet.agent import Agent, BeltAgent
    from flyingbelt.fleet.client import FleetClient

    logging.basicConfig(level=logging.WARNING, format="%(asctime)s %(levelname)s %(message)s")
    inst = _installation(args)
    belts = inst.select(args.belts)
    boards = [VirtualBoard(flash=_flash(b.id)).start() for b in belts]
    agents = [BeltAgent(b, board.port, inst.password(b.user), inst.silence_s, inst.broker.root)
              for b, board in zip(belts, boards, strict=True)]
    agent = Agent(inst.broker.url, agents, inst.broker.cafile).start()
    try:
        if not agent.wait_connected(10):
            raise RuntimeError(f"the agents could not reach the broker at {inst.broker.url} "
                               "(is `flyingbelt fleet broker` running?)")
        print(f"{len(belts)} virtual boards and their agents on {inst.broker.url}", flush=True)
        if not args.no_home:
            with FleetClient(inst) as c:
                res = c.home([b.id for b in belts])
            print(f"homed {sum(r.ok for r in res)}/{len(res)} belts; Ctrl-C stops them",
                  flush=True)
        _wait_for_signal()
    finally:
        agent.stop()
        for b in boards:
            b.stop()
    return 0


def cmd_run(args) -> int:
    from tqdm import tqdm

    from flyingbelt.fleet.client import FleetClient
    from flyingbelt.fleet.coordinator import TargetStreamer, run_vision
    from flyingbelt.fleet.scene import MultiCameraScene

    inst = _installation(args)
    if args.video:
        frames, n = _videos(inst, args.video), None
    else:
        scene = MultiCameraScene(inst.cameras, duration_s=args.duration)
        frames, n = scene.frames(), int(scene.duration_s * scene.fps)
    with FleetClient(inst, coordinator_status=True) as c:
        streamer = TargetStreamer(c.client, [b.id for b in inst.belts], inst.broker.root,
                                  inst.rate_hz).start()
        try:
            with tqdm(total=n, desc="coordinator", unit="frame") as bar:
                steps = run_vision(inst, frames, streamer=streamer, realtime=not args.fast,
                                   on_step=lambda s: bar.update())
        finally:
            streamer.stop()
    seen = max((len(s.visitors) for s in steps), default=0)
    print(f"{len(steps)} frames of {len(inst.cameras)} cameras, up to {seen} visitors at once; "
          f"targets sent: {sum(streamer.sent.values())} to {len(inst.belts)} belts "
          f"({streamer.late_ticks} late ticks)")
    return 0


def _videos(inst, specs: list[str]):
    from flyingbelt.vision.pipeline import frames_from

    sources = {}
    for spec in specs:
        cam, _, path = spec.partition("=")
        if cam not in {c.id for c in inst.cameras} or not path:
            raise ValueError(f"--video must be CAMERA_ID=PATH with a camera of the installation, "
                             f"got {spec!r}")
        sources[cam] = frames_from(path)
    while True:
        views, t = {}, 0.0
        for cam, it in sources.items():
            try:
                t, views[cam] = next(it)
            except StopIteration:
                return
        yield t, views


def _client(args, user: str):
    from flyingbelt.fleet.client import FleetClient

    inst = _installation(args)
    return inst, FleetClient(inst, user, url=args.broker, cafile=args.cafile or "")


def cmd_status(args) -> int:
    from flyingbelt.fleet.agent import STATUS_PERIOD_S

    inst, c = _client(args, "viewer")
    with c:
        status = c.wait_status([b.id for b in inst.belts], 2.0)
    if args.json:
        print(json.dumps(status, indent=1))
        return 0
    cols = ("belt", "online", "state", "crc", "taps", "fw", "frames", "gaps", "errors",
            "refused", "age_s")
    rows = []
    for b in inst.belts:
        s = status.get(b.id, {"online": False, "reason": "never seen"})
        age = f"{time.time() - s['t']:.1f}" if "t" in s else "-"
        online = "yes" if s.get("online") and s.get("board", True) else \
            ("no board" if s.get("online") else "OFFLINE")
        if s.get("online") and "t" in s and time.time() - s["t"] > 5 * STATUS_PERIOD_S:
            online = "silent"  # a retained status that nobody refreshes any more
        rows.append((b.id, online, s.get("state", "-"), s.get("crc", "-"), s.get("taps", "-"),
                     s.get("fw", "-"), s.get("frames", "-"), s.get("gaps", "-"),
                     s.get("errors", "-"), s.get("refused", "-"), age))
    widths = [max(len(str(x)) for x in col) for col in zip(cols, *rows, strict=True)]
    for r in (cols, *rows):
        print("  ".join(str(x).rjust(w) for x, w in zip(r, widths, strict=True)))
    off = sum(r[1] != "yes" for r in rows)
    print(f"{len(rows) - off}/{len(rows)} belts online")
    return 0


def _summary(results, what: str) -> int:
    for r in results:
        print(f"  belt {r.belt:>4}: {'ok    ' if r.ok else 'FAILED'} {r.detail}")
    ok = sum(r.ok for r in results)
    print(f"{what}: {ok}/{len(results)} belts succeeded"
          + ("" if ok == len(results) else
             f"; failed: {', '.join(r.belt for r in results if not r.ok)}"))
    return 0 if ok == len(results) else 1


def cmd_upload(args) -> int:
    from concurrent.futures import ThreadPoolExecutor

    from flyingbelt.shaping.coeffs import load_xml

    shaper = load_xml(args.xml)  # validated before anything is sent
    inst, c = _client(args, "coordinator")
    belts = [b.id for b in inst.select(args.belts)]
    with c, ThreadPoolExecutor(max_workers=8) as pool:
        results = list(pool.map(lambda b: c.upload(shaper, b), belts))
    return _summary(results, f"upload of {args.xml} ({shaper.n} taps)")


def cmd_update_firmware(args) -> int:
    from concurrent.futures import ThreadPoolExecutor

    image = Path(args.image).read_bytes()
    inst, c = _client(args, "coordinator")
    belts = [b.id for b in inst.select(args.belts)]
    with c, ThreadPoolExecutor(max_workers=8) as pool:
        results = list(pool.map(lambda b: c.update_firmware(b, image, args.version), belts))
    return _summary(results, f"firmware {args.version} ({len(image)} bytes)")


def cmd_home(args) -> int:
    inst, c = _client(args, "coordinator")
    with c:
        return _summary(c.home([b.id for b in inst.select(args.belts)]), "home")


def cmd_stop(args) -> int:
    inst, c = _client(args, "coordinator")
    with c:
        return _summary(c.broadcast([b.id for b in inst.select(args.belts)], "STOP"), "stop")


def _common(p, belts: bool = False) -> None:
    p.add_argument("--installation", metavar="FILE",
                   help="installation TOML (default: data/installation.toml)")
    p.add_argument("--broker", metavar="URL", help="mqtt://HOST:PORT or mqtts://HOST:PORT "
                   "(default: the installation's)")
    p.add_argument("--cafile", help="CA certificate for mqtts://")
    if belts:
        p.add_argument("--belts", default="all", help="all, or comma-separated belt ids")


def register(sub) -> None:
    p = sub.add_parser("agent", help="bridge boards (serial or virtual) to the fleet's broker")
    _common(p)
    p.add_argument("--belt", action="append", required=True, help="belt id (repeatable)")
    p.add_argument("--port", action="append", required=True,
                   help="its serial port, 'virtual' (a virtual board) or 'loopback' (a "
                   "stand-in that only answers, for scale tests); one per --belt")
    p.add_argument("--silence", type=float, help="idle after this many seconds without "
                   "targets [s] (default: the installation's silence_s)")
    p.add_argument("--stats", help="write counters and target latencies here on exit (JSON)")
    p.set_defaults(func=cmd_agent)

    fleet = sub.add_parser("fleet", help="many belts over MQTT: broker, simulate, run, "
                           "status, upload, home, stop")
    fs = fleet.add_subparsers(dest="fleet_command", required=True)
    p = fs.add_parser("broker", help="write mosquitto's config, users and ACL; start a demo "
                      "broker on 127.0.0.1")
    _common(p)
    p.add_argument("--dir", help="where the files go (default: out/fleet/broker)")
    p.add_argument("--port", type=int, help="listener port (default: the installation's; "
                   "8883 with --production)")
    p.add_argument("--production", action="store_true",
                   help="a venue's config: TLS (openssl certificates), persistence, all "
                   "interfaces; written, not started")
    p.add_argument("--host", default="127.0.0.1", help="the broker's name for its certificate")
    p.add_argument("--no-start", action="store_true", help="only write the files")
    p.set_defaults(func=cmd_broker)
    p = fs.add_parser("simulate", help="a virtual board and an agent for every belt")
    _common(p, belts=True)
    p.add_argument("--no-home", action="store_true", help="do not home the belts")
    p.set_defaults(func=cmd_simulate)
    p = fs.add_parser("run", help="the coordinator: cameras → floor map → each belt's target")
    _common(p)
    p.add_argument("--video", action="append", metavar="CAMERA=PATH",
                   help="a video or image folder per camera (default: the synthetic scene)")
    p.add_argument("--duration", type=float, default=50.0, help="synthetic scene length [s]")
    p.add_argument("--fast", action="store_true", help="do not pace frames in real time")
    p.set_defaults(func=cmd_run)
    p = fs.add_parser("status", help="every belt: online, state, shaper CRC, firmware, gaps, "
                      "errors (read-only viewer)")
    _common(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_status)
    p = fs.add_parser("upload", help="upload a shaper to belts, verified per belt")
    _common(p, belts=True)
    p.add_argument("xml", help="a coefficient file from `flyingbelt design -o`")
    p.set_defaults(func=cmd_upload)
    p = fs.add_parser("update-firmware", help="over-the-air firmware update: the image "
                      "checked by its SHA-256 on the board, a trial boot, then validated")
    _common(p, belts=True)
    p.add_argument("image", help="firmware image file")
    p.add_argument("--version", required=True, help="its version (≤ 16 characters)")
    p.set_defaults(func=cmd_update_firmware)
    p = fs.add_parser("home", help="home belts on their hall sensors")
    _common(p, belts=True)
    p.set_defaults(func=cmd_home)
    p = fs.add_parser("stop", help="stop belts where they are")
    _common(p, belts=True)
    p.set_defaults(func=cmd_stop)
