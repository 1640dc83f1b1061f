"""The board: ``virtual-board``, ``upload``, ``status``, ``home``, ``stream``."""

from __future__ import annotations

import json

from flyingbelt.cli.common import add_port, port_from


def cmd_virtual_board(args) -> int:
    import signal
    import time

    from flyingbelt.device.virtual import VirtualBoard

    board = VirtualBoard(flash=args.flash, lockstep=args.lockstep, link=args.link).start()
    print(board.port, flush=True)
    signal.signal(signal.SIGTERM, lambda *_: board.stop())
    try:
        while board.proc is not None and board.proc.poll() is None:
            time.sleep(0.2)
    except KeyboardInterrupt:
        pass
    finally:
        board.stop()
    return 0


def cmd_upload(args) -> int:
    from flyingbelt.device import BeltClient, board_compatibility
    from flyingbelt.device.strategy_files import load_coefficients, strategy_problems

    strategy = load_coefficients(args.xml)  # validated before anything is sent
    problems = [p for s in strategy.shapers for p in board_compatibility(s)]
    if len(strategy.shapers) > 1:
        problems += strategy_problems(strategy)
    if problems:
        raise ValueError(f"{args.xml} cannot be uploaded to the board: " + "; ".join(problems))
    with BeltClient(port_from(args)) as belt:
        crc = belt.upload(strategy)  # checked again against what the board says in HELLO
    if len(strategy.shapers) == 1:
        print(f"uploaded and verified: {strategy.shapers[0].n} taps, crc32 {crc:08x}")
    else:
        print(f"uploaded and verified: {strategy.name}, "
              f"{len(strategy.shapers)} classes of {'+'.join(str(s.n) for s in strategy.shapers)}"
              f" taps, crc32 {crc:08x}")
    return 0


def cmd_status(args) -> int:
    from flyingbelt.device import BeltClient

    with BeltClient(port_from(args)) as belt:
        st = belt.status()
    if args.json:
        doc = {"state": st["state"], "position_steps": int(st["pos"]),
               "target_steps": int(st["target"]), "shaper_crc32": st["crc"].lower(),
               "shaper_taps": int(st["taps"]), "ts_us": int(st["ts_us"]),
               "frames": int(st["frames"]), "gaps": int(st["gaps"]), "errors": int(st["errors"]),
               "firmware": st["fw"], "protocol": int(st["proto"])}
        for key in ("dropped", "turns"):  # reported by firmware that keeps the link contract
            if key in st:
                doc[key] = int(st[key])
        if "store" in st:
            doc["store"] = st["store"]
        if "classes" in st:  # a firmware with the router: the strategy it runs
            doc["classes"] = int(st["classes"])
            doc["edges_steps"] = [int(e) for e in st["edges"].split(",") if e != "-"]
            doc["class_taps"] = [int(n) for n in st["class_taps"].split(",")]
            doc["class_crc32"] = st["class_crc"].lower().split(",")
        print(json.dumps(doc))
        return 0
    for k, v in st.items():
        print(f"{k:>10}: {v}")
    return 0


def cmd_home(args) -> int:
    from flyingbelt.device import BeltClient

    with BeltClient(port_from(args)) as belt:
        belt.home()
    print("homed")
    return 0


def read_angles_csv(path: str):
    """The angles [deg] of a one-column CSV, every one checked before anything is sent."""
    import numpy as np

    from flyingbelt.device.protocol import check_angles

    try:
        angles = np.loadtxt(path, delimiter=",", ndmin=1)
    except (OSError, ValueError) as e:
        raise ValueError(f"cannot read angles from {path}: {e}") from None
    if angles.ndim != 1 or angles.size == 0:
        raise ValueError(f"{path}: expected one column of angles [deg], got shape "
                         f"{angles.shape}")
    check_angles(angles, path)
    return angles


def cmd_stream(args) -> int:
    from flyingbelt.device import BeltClient
    from flyingbelt.device.client import angles_for_move
    from flyingbelt.device.protocol import check_angles

    if args.csv:
        angles = read_angles_csv(args.csv)
    else:
        angles = angles_for_move(args.start, args.to, args.hold)
        check_angles(angles, "--start/--to")
    with BeltClient(port_from(args)) as belt:
        n = belt.stream(angles, paced=not args.unpaced)
        st = belt.status()
    print(f"streamed {n} frames at 100 Hz; board: {st['frames']} frames, {st['gaps']} gaps, "
          f"position {st['pos']} steps")
    return 0


def register(sub) -> None:
    p = sub.add_parser("virtual-board",
                       help="run the host-built firmware on a pty; prints its port")
    p.add_argument("--flash", metavar="FILE", help="persist the board's flash in FILE")
    p.add_argument("--link", metavar="PATH", help="a stable symlink to the pty")
    p.add_argument("--lockstep", action="store_true", help="one 10 ms tick per target frame")
    p.set_defaults(func=cmd_virtual_board)
    p = sub.add_parser("upload", help="upload a shaper or strategy XML to the board, verified "
                                      "by CRC")
    add_port(p)
    p.add_argument("xml", help="a coefficient file from `flyingbelt design [--strategy NAME] -o`")
    p.set_defaults(func=cmd_upload)
    p = sub.add_parser("status", help="the board's state, position and active shaper")
    add_port(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_status)
    p = sub.add_parser("home", help="home the stage on its hall sensor")
    add_port(p)
    p.set_defaults(func=cmd_home)
    p = sub.add_parser("stream",
                       help="stream 100 Hz targets (a move, or a CSV of angles in degrees)")
    add_port(p)
    p.add_argument("--start", type=float, default=0.0, help="first target [deg]")
    p.add_argument("--to", type=float, default=180.0, help="target to move to [deg]")
    p.add_argument("--hold", type=float, default=10.0, help="seconds to stream [s]")
    p.add_argument("--csv", help="stream these angles [deg] instead, one per 10 ms")
    p.add_argument("--unpaced", action="store_true",
                   help="as fast as acknowledged (a --lockstep virtual board)")
    p.set_defaults(func=cmd_stream)
