"""``flyingbelt twin``: the whole installation in simulation — crowd, camera, vision, firmware,
belt — with a table per strategy, a video and plots."""

from __future__ import annotations

import math
import sys
from pathlib import Path


def cmd_twin(args) -> int:
    from flyingbelt import quick
    from flyingbelt.io import atomic_write_text
    from flyingbelt.twin import plots, table, video
    from flyingbelt.twin.crowd import Room
    from flyingbelt.twin.run import TwinConfig, run_twin

    duration = args.duration if args.duration is not None else (
        20.0 if args.quick or quick() else 60.0)
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"--duration must be > 0 s, got {duration:g}")
    belts = []
    for text in args.belt or ["0,0"]:
        try:
            x, y = (float(v) for v in text.split(","))
        except ValueError:
            raise ValueError(f"--belt takes an X,Y floor position [m], got {text!r}") from None
        belts.append((x, y))
    cfg = TwinConfig(duration_s=duration, strategies=tuple(args.strategies), seed=args.seed,
                     board=args.board, room=Room(belts=tuple(belts)))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = run_twin(cfg, progress=not args.no_progress)
    md = table.markdown(result.runs)
    print(md, end="")
    atomic_write_text(out / "twin_table.md", md)
    atomic_write_text(out / "twin_table.csv", table.csv(result.runs))
    written = [out / "twin_table.md", out / "twin_table.csv", *plots.save_all(result, out)]
    if not args.no_video:
        written.append(video.write(result, out / f"twin.{args.video_format}"))
    err = result.vision_error_m
    inside = err[err < 1.0]
    print(f"vision: {len(result.records)} frames, tracks within {100 * inside.mean():.1f} cm "
          f"of the ground truth on average ({inside.size} of {err.size} within 1 m)")
    print(f"belt model: {cfg.duration_s:g} s of scene in "
          f"{max(r.sim_wall_s for r in result.runs.values()):.2f} s at most per strategy: "
          f"{result.realtime_ratio:.1f}x faster than real time")
    for p in written:
        print(f"wrote {p}")
    return 0


def register(sub) -> None:
    from flyingbelt.twin.firmware import BOARDS
    from flyingbelt.twin.strategies import DEFAULT, NAMES

    p = sub.add_parser("twin", help="the installation in simulation: crowd -> vision -> "
                       "firmware -> belt, a table per strategy, video and plots")
    p.add_argument("--duration", type=float, help="scene length [s] (default 60; 20 with "
                   "--quick)")
    p.add_argument("--strategies", nargs="+", default=list(DEFAULT), metavar="NAME",
                   help=f"among {', '.join(NAMES)} (default: {' '.join(DEFAULT)})")
    p.add_argument("--out", default="twin-out", help="folder for the table, plots and video")
    p.add_argument("--belt", action="append", metavar="X,Y",
                   help="a belt's floor position [m] in the 8 x 6 m room, the camera over 0,0; "
                   "repeat for several (default: one belt at 0,0; negative: --belt=-1.5,2)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--board", choices=BOARDS, default="model",
                   help="'model': the Python mirror of the firmware (bit-exact); 'virtual': "
                   "the firmware build on a pty")
    p.add_argument("--quick", action="store_true", help="a 20 s scene")
    p.add_argument("--no-video", action="store_true", help="skip the video")
    p.add_argument("--video-format", choices=("mp4", "avi"), default="mp4")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=cmd_twin)


if __name__ == "__main__":
    sys.exit("run as: flyingbelt twin")
