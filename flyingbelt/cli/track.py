"""``flyingbelt track``: overhead tracking, visitors → the belt's angle."""

from __future__ import annotations

import sys


def cmd_track(args) -> int:
    import os
    import warnings

    import numpy as np

    from flyingbelt.vision.config import load_config, write_track_log
    from flyingbelt.vision.monitor import VideoMonitor
    from flyingbelt.vision.pipeline import frames_from, targets_at_100hz, track_frames
    from flyingbelt.vision.synthetic import SceneRenderer

    center = None
    if args.center:
        try:
            center = [float(v) for v in args.center.split(",")]
        except ValueError:
            raise ValueError(f"--center must be X,Y pixels, got {args.center!r}") from None
    cfg = load_config(args.config, center=center, home_deg=args.home_deg,
                      threshold_deg=args.threshold, idle_deg=args.idle,
                      idle_delay_s=args.idle_delay)
    if args.source == "synthetic":
        scene = SceneRenderer(cfg.camera, duration_s=args.duration)
        frames, fps = scene.frames(), scene.fps
    else:
        frames, fps = frames_from(args.source), 10.0
    monitor = VideoMonitor(args.monitor, cfg.camera, fps) if args.monitor else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        records = track_frames(frames, cfg.camera, policy=cfg.policy(), fps=fps,
                               on_frame=monitor)
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    if monitor is not None:
        monitor.close()
    if args.log:
        write_track_log(args.log, records)
    sent = [r for r in records if r.sent is not None]
    print(f"{len(records)} frames, {len(sent)} angle updates; people seen: "
          f"{len({v[0] for r in records for v in r.visitors})}")
    targets = np.degrees(targets_at_100hz(records))
    port = args.port or os.environ.get("FLYINGBELT_PORT", "")
    from flyingbelt.device import BeltClient

    if port:
        with BeltClient(port) as belt:
            n = belt.stream(targets)
        print(f"streamed {n} targets at 100 Hz to {port}")
    else:  # the default device: a virtual board, one tick per target
        from flyingbelt.device.virtual import VirtualBoard

        with VirtualBoard(lockstep=True) as vb, BeltClient(vb.port) as belt:
            belt.home()
            n = belt.stream(targets, paced=False)
            st = belt.status()
        print(f"streamed {n} targets to a virtual board: {st['frames']} frames, "
              f"{st['gaps']} gaps, final position {st['pos']} steps")
    for label, path in (("monitor", args.monitor), ("log", args.log)):
        if path:
            print(f"{label}: {path}")
    return 0


def register(sub) -> None:
    p = sub.add_parser("track", help="overhead tracking: visitors -> the belt's angle "
                       "(synthetic by default)")
    p.add_argument("--source", default="synthetic",
                   help="'synthetic' (default), a camera index, a video file or an image folder")
    p.add_argument("--config", metavar="TOML", help="vision.toml (see data/vision.toml)")
    p.add_argument("--center", metavar="X,Y", help="the belt's centre in the image [px]")
    p.add_argument("--home-deg", type=float, help="the belt's home direction [deg]")
    p.add_argument("--threshold", type=float, help="resend beyond this change [deg]")
    p.add_argument("--idle", type=float, help="idle angle [deg]")
    p.add_argument("--idle-delay", type=float, help="seconds with nobody before idling")
    p.add_argument("--duration", type=float, default=75.0, help="synthetic scene length [s]")
    p.add_argument("--monitor", help="annotated frames: a video file (.avi/.mp4) or a folder")
    p.add_argument("--log", metavar="CSV", help="t,angle_deg,visitor_id per frame")
    p.add_argument("--port", help="stream to this board (default: $FLYINGBELT_PORT, else a "
                   "virtual board)")
    p.set_defaults(func=cmd_track)
