"""``flyingbelt <verb>``: the command line for engineers and installers.

Degrees appear only here and in files/plots; everything inside is SI and radians.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable

from flyingbelt.params import load_belt
from flyingbelt.units import rad2deg


def _belt(args):
    return load_belt(args.belt)


def cmd_modes(args) -> int:
    from flyingbelt.model.linear import linearize

    lin = linearize(_belt(args))
    rows = [{"name": m.name, "omega_rad_s": m.omega, "f_hz": m.f_hz, "xi": m.xi}
            for m in lin.modes]
    if args.json:
        print(json.dumps({"modes": rows}, indent=2))
        return 0
    print(f"belt: {args.belt or 'paper'}   (equilibrium nutation "
          f"{rad2deg(lin.eq.theta2):.3f} deg)")
    print(f"{'mode':<22}{'omega [rad/s]':>14}{'f [Hz]':>10}{'period [s]':>12}{'xi':>8}")
    for m in lin.modes:
        print(f"{m.name:<22}{m.omega:>14.4f}{m.f_hz:>10.4f}{m.period_s:>12.4f}{m.xi:>8.4f}")
    print("paper (Table 'Model parameters'): 2.58 and 3.55 rad/s")
    return 0


ORDERS = {"zv": 0, "zvd": 1, "zvdd": 2}


def _design_modes(args):
    from flyingbelt.modes import ModalSet

    if args.modes:
        modes = ModalSet.load(args.modes)
        return modes.with_order(ORDERS[args.order]) if args.order else modes
    if not args.omega:
        raise ValueError("give --omega (rad/s) or --modes FILE")
    xi = args.xi if args.xi is not None else [0.0]
    if len(xi) == 1:
        xi = xi * len(args.omega)
    if len(xi) != len(args.omega):
        raise ValueError(f"got {len(args.omega)} --omega values but {len(xi)} --xi values")
    return ModalSet.from_arrays(args.omega, xi, order=ORDERS[args.order or "zvd"])


def _swing_named(modes):
    """The modes, with the lowest one named "swing" if none is (``--omega`` gives no names)."""
    from flyingbelt.modes import ModalSet, Mode
    from flyingbelt.shaping.turns import has_swing

    if has_swing(modes):
        return modes
    first = modes[0]
    return ModalSet((Mode(first.omega, first.xi, "swing", first.band, first.order),
                     *list(modes)[1:]))


def cmd_design(args) -> int:
    from flyingbelt.shaping import design, design_time_optimal
    from flyingbelt.shaping.coeffs import save_xml
    from flyingbelt.shaping.turns import design_for_turns, swing_omegas, worst_turn_residual
    from flyingbelt.units import DEG

    worst = None
    modes = _design_modes(args)
    if args.max_turn is not None:
        shaper = design_for_turns(_swing_named(modes), args.ts, args.sf,
                                  args.max_turn * DEG, time_optimal=args.time_optimal)
        modes = shaper.modes  # the turn nodes are conditions of the shaper too
        worst = worst_turn_residual(shaper, swing_omegas(modes), args.max_turn * DEG)
    elif args.time_optimal:
        shaper = design_time_optimal(modes, args.ts)
    else:
        shaper = design(modes, args.ts, args.sf, use_bands=args.bands)
    if args.output:
        save_xml(shaper, args.output)
    residual = shaper.residual_at_modes()
    if args.json:
        print(json.dumps({"n_min": shaper.n_min, "n": shaper.n, "ts_s": shaper.ts_s,
                          "s_f": shaper.s_f, "duration_s": shaper.duration_s,
                          "h2_norm_sq": shaper.h2_norm_sq,
                          "residual": dict(zip([m.name for m in modes], residual, strict=True)),
                          "turn_residual": worst, "taps": shaper.taps.tolist()}))
        return 0
    print(f"{shaper.kind} shaper, Ts = {1e3 * shaper.ts_s:g} ms, s_f = {shaper.s_f}")
    print(f"  n_min = {shaper.n_min} taps ({(shaper.n_min - 1) * shaper.ts_s:.2f} s), "
          f"n = {shaper.n} taps, duration {shaper.duration_s:.2f} s, "
          f"||h||^2 = {shaper.h2_norm_sq:.6g}")
    for m, v in zip(modes, residual, strict=True):
        lo, hi = shaper.band(m.omega, m.xi)
        print(f"  {m.name:<10} omega {m.omega:.4f} rad/s, xi {m.xi:.4f}: residual {v:.2e}, "
              f"residual <= 5 % for {lo:.3f}..{hi:.3f} rad/s")
    if worst is not None:
        print(f"  worst swing after a move of up to {args.max_turn:g} deg: R = {worst:.3g} "
              "(metres of swing per metre of the CoM's offset from the axis)")
    if args.output:
        print(f"  written: {args.output}")
    return 0


def cmd_identify(args) -> int:
    import warnings

    from flyingbelt.identify import IdentificationWarning, identify_log

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IdentificationWarning)  # reported below, once
        ident = identify_log(args.log, signals=args.signal, max_modes=args.max_modes,
                             reaction_sd_s=args.reaction_sd)
    if args.output:
        ident.modal_set().save(args.output)
    if args.json:
        print(json.dumps(ident.to_json(), indent=2))
        return 0
    print(f"{args.log}: {ident.kind} log")
    print(f"{'mode':<10}{'omega [rad/s]':>14}{'95 % interval':>22}{'xi':>9}{'from':>20}")
    for m in ident.modes:
        xi = "-" if m.xi is None else f"{m.xi:.4f}"
        ci = f"{m.omega_ci[0]:.4f} .. {m.omega_ci[1]:.4f}"
        print(f"{m.name:<10}{m.omega:>14.4f}{ci:>22}{xi:>9}{m.source:>20}")
    for v in ident.verdicts:
        print(f"warning: {v}")
    if args.output:
        print(f"written: {args.output}  (use: flyingbelt design --modes {args.output} --bands)")
    return 0


def cmd_header(args) -> int:
    from pathlib import Path

    from flyingbelt.io import atomic_write_text
    from flyingbelt.shaping import default_shaper
    from flyingbelt.shaping.coeffs import to_c_header

    text = to_c_header(default_shaper())
    if args.output:
        atomic_write_text(Path(args.output), text)
    else:
        sys.stdout.write(text)
    return 0


def _port(args) -> str:
    import os

    port = args.port or os.environ.get("FLYINGBELT_PORT", "")
    if not port:
        raise ValueError("no port: give --port or set FLYINGBELT_PORT "
                         "(`flyingbelt virtual-board` prints one)")
    return port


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
    from flyingbelt.device import BeltClient
    from flyingbelt.shaping.coeffs import load_xml

    shaper = load_xml(args.xml)  # validated before anything is sent
    with BeltClient(_port(args)) as belt:
        crc = belt.upload(shaper)
    print(f"uploaded and verified: {shaper.n} taps, crc32 {crc:08x}")
    return 0


def cmd_status(args) -> int:
    from flyingbelt.device import BeltClient

    with BeltClient(_port(args)) as belt:
        st = belt.status()
    if args.json:
        doc = {"state": st["state"], "position_steps": int(st["pos"]),
               "target_steps": int(st["target"]), "shaper_crc32": st["crc"].lower(),
               "shaper_taps": int(st["taps"]), "ts_us": int(st["ts_us"]),
               "frames": int(st["frames"]), "gaps": int(st["gaps"]), "errors": int(st["errors"]),
               "firmware": st["fw"], "protocol": int(st["proto"])}
        print(json.dumps(doc))
        return 0
    for k, v in st.items():
        print(f"{k:>10}: {v}")
    return 0


def cmd_home(args) -> int:
    from flyingbelt.device import BeltClient

    with BeltClient(_port(args)) as belt:
        belt.home()
    print("homed")
    return 0


def cmd_stream(args) -> int:
    import numpy as np

    from flyingbelt.device import BeltClient
    from flyingbelt.device.client import angles_for_move

    if args.csv:
        angles = np.loadtxt(args.csv, delimiter=",", ndmin=1)
    else:
        angles = angles_for_move(args.start, args.to, args.hold)
    if not np.all(np.isfinite(angles)):
        raise ValueError("the angles to stream must be finite (found NaN or inf)")
    with BeltClient(_port(args)) as belt:
        n = belt.stream(angles, paced=not args.unpaced)
        st = belt.status()
    print(f"streamed {n} frames at 100 Hz; board: {st['frames']} frames, {st['gaps']} gaps, "
          f"position {st['pos']} steps")
    return 0


def cmd_reproduce(args) -> int:
    import warnings
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tqdm.auto import tqdm

    from flyingbelt import plots, scenarios
    from flyingbelt.io import atomic_write_text
    from flyingbelt.model.linear import linearize
    from flyingbelt.shaping import paper_modes
    from flyingbelt.shaping.coeffs import save_xml

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    belt = _belt(args)
    both = args.actuator == "stepper"  # then the ideal joint too, for the acceptance check
    n_runs = len(scenarios.STRATEGIES + scenarios.BEYOND) + (4 if both else 0)
    bar = tqdm(total=n_runs + 3, desc="reproduce", unit="step")
    lin = linearize(belt)
    modes = lin.modal_set() if args.modes == "model" else paper_modes()
    bar.update(1)
    sc = scenarios.Scenario(actuator=args.actuator)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        results, shapers = scenarios.run(belt, sc, modes, progress=bar)
        ideal = results
        if both:
            ideal, _ = scenarios.run(belt, scenarios.Scenario(actuator="ideal"), modes,
                                     strategies=("constant_velocity", *scenarios.SHAPED),
                                     progress=bar)
    paper_shapers = scenarios.shapers_for(paper_modes(), sc, turns=False)
    bar.update(1)
    atomic_write_text(out / "table.md", scenarios.table_markdown(results))
    atomic_write_text(out / "table.csv", scenarios.table_csv(results))
    atomic_write_text(out / "table_extended.csv", scenarios.table_csv(
        results, tuple(results), (*scenarios.COLUMNS, "twist_pkpk_deg")))
    if both:
        atomic_write_text(out / "table_ideal.md", scenarios.table_markdown(ideal))
    save_xml(shapers["h2"], out / "shaper.xml")
    if "h2_turns" in shapers:
        save_xml(shapers["h2_turns"], out / "shaper_turns.xml")
    plots.ptp(results)
    plt.savefig(out / "ptp.png", dpi=110, bbox_inches="tight")
    plots.frf(lin)
    plt.savefig(out / "frf.png", dpi=110, bbox_inches="tight")
    plots.sensitivity({f"{k} ({args.modes} modes)": v for k, v in shapers.items()}
                      | {f"{k} (paper modes)": v for k, v in paper_shapers.items()},
                      modes.omega)
    plt.savefig(out / "sensitivity.png", dpi=110, bbox_inches="tight")
    plt.close("all")
    firmware = _firmware_check(shapers["h2"], out)
    bar.update(1)
    bar.close()
    print(f"\nbelt {belt.name}: modes " + ", ".join(f"{m.name} {m.omega:.4f}" for m in lin.modes)
          + " rad/s (paper 2.58, 3.55)")
    ours = shapers["time_optimal"].duration_s, shapers["h2"].duration_s
    theirs = paper_shapers["time_optimal"].duration_s, paper_shapers["h2"].duration_s
    print(f"shapers from the {args.modes} modes: time-optimal {ours[0]:.2f} s, H2 {ours[1]:.2f} s;"
          f" from the paper's modes {theirs[0]:.2f} s, {theirs[1]:.2f} s (paper 4.6, 5.4); "
          f"actuator: {args.actuator}\n")
    print("ours (paper)")
    print(scenarios.table_markdown(results))
    for w in {str(c.message) for c in caught if "slack" in str(c.message)}:
        print(f"warning: {w}")
    for s, (_, _, rep) in results.items():
        if rep is not None and rep.max_lag_rad > math.radians(10.0):
            print(f"note: the stepper could not follow the {s} reference "
                  f"(lag up to {math.degrees(rep.max_lag_rad):.1f} deg)")
    for name, res in (("ideal joint", ideal), ("stepper model", results if both else None)):
        if res is not None:
            print(_acceptance_lines(name, res, shapers))
    print(firmware)
    print(f"written: {', '.join(sorted(p.name for p in out.iterdir()))} in {out}/")
    return 0


def _acceptance_lines(name: str, results: dict, shapers: dict) -> str:
    from flyingbelt import scenarios

    lines = [f"residual torsion vs constant velocity ({name}; bar: >= 100x, settled <= 0.5 s "
             "after the shaper):"]
    for a in scenarios.acceptance(results, shapers):
        after = "never settles" if math.isinf(a.settle_after_shaper_s) else \
            f"settled {a.settle_after_shaper_s:+.2f} s after the shaper"
        lines.append(f"  {a.strategy:<13} {a.ratio:7.1f}x, {after}: "
                     f"{'met' if a.met else 'not met'}")
    return "\n".join(lines)


def _firmware_check(shaper, out) -> str:
    """The simulated ESP32 (the virtual board): upload the H2 shaper, home, stream the 180° move
    at 100 Hz, and compare the firmware's shaped command with the Python shaper's."""
    from flyingbelt.device import BeltClient
    from flyingbelt.device.client import angles_for_move
    from flyingbelt.device.virtual import VirtualBoard, firmware_vs_follower, firmware_vs_shaper

    trace = out / "firmware_trace.csv"
    try:
        with VirtualBoard(lockstep=True, trace=trace) as vb, BeltClient(vb.port) as belt:
            crc = belt.upload(shaper)
            belt.home()
            angles = angles_for_move(0.0, 180.0, hold_s=8.0)
            belt.stream(angles, paced=False)
            st = belt.status()
    except (RuntimeError, OSError) as e:
        return f"firmware check skipped: the virtual board could not run ({e})"
    _, _, diff = firmware_vs_shaper(trace, shaper, len(angles))
    _, _, stage = firmware_vs_follower(trace, len(angles))
    return (f"simulated ESP32 (virtual board): shaper crc32 {crc:08x} verified, {st['frames']} "
            f"frames, {st['gaps']} gaps; firmware FIR vs Python shaper: max {diff:.4f} steps; "
            f"stage vs Python follower: max {stage:.0f} steps ({st.get('limited', '?')} ticks "
            "limited)")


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


COMMANDS: dict[str, tuple[Callable, str]] = {
    "track": (cmd_track, "overhead tracking: visitors -> the belt's angle (synthetic by default)"),
    "reproduce": (cmd_reproduce, "the paper's PTP comparison end to end (the main job)"),
    "virtual-board": (cmd_virtual_board, "run the host-built firmware on a pty; prints its port"),
    "upload": (cmd_upload, "upload a shaper XML to the board, verified by CRC"),
    "status": (cmd_status, "the board's state, position and active shaper"),
    "home": (cmd_home, "home the stage on its hall sensor"),
    "stream": (cmd_stream, "stream 100 Hz targets (a move, or a CSV of angles in degrees)"),
    "modes": (cmd_modes, "the belt's modes: omega [rad/s], f [Hz], xi, name"),
    "design": (cmd_design, "design an input shaper (time-optimal LP, then H2 QP) -> XML"),
    "header": (cmd_header, "regenerate the firmware's default shaper header"),
    "identify": (cmd_identify, "the belt's modes from a period log or a time-series log"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="flyingbelt", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("modes", help=COMMANDS["modes"][1])
    p.add_argument("--belt", metavar="FILE", help="belt TOML (default: the paper's belt)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p = sub.add_parser("design", help=COMMANDS["design"][1])
    p.add_argument("--omega", type=float, nargs="+", metavar="RAD_S", help="modal frequencies")
    p.add_argument("--xi", type=float, nargs="+", help="damping ratios (one, or one per mode)")
    p.add_argument("--modes", metavar="FILE", help="a modes file (from `flyingbelt identify`)")
    p.add_argument("--order", choices=list(ORDERS), help="robustness order (default zvd)")
    p.add_argument("--ts", type=float, default=0.01, help="sampling period [s] (default 0.01)")
    p.add_argument("--sf", type=float, default=0.15, help="smoothing factor in [0, 1]")
    p.add_argument("--time-optimal", action="store_true", help="the LP shaper, no smoothing")
    p.add_argument("--bands", action="store_true",
                   help="robust over each mode's uncertainty band (from a modes file)")
    p.add_argument("--max-turn", type=float, metavar="DEG",
                   help="turn-robust: add turn nodes so that moves up to DEG leave (almost) no "
                        "swing (the lowest mode is the swing unless one is named swing)")
    p.add_argument("-o", "--output", metavar="XML", help="write the coefficient file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p = sub.add_parser("identify", help=COMMANDS["identify"][1])
    p.add_argument("log", help="CSV: 'mode,cycles,seconds' or 't,<signal>,...' (degrees)")
    p.add_argument("--signal", action="append", help="only this signal (repeatable)")
    p.add_argument("--max-modes", type=int, default=3, help="per signal (default 3)")
    p.add_argument("--reaction-sd", type=float, default=0.1,
                   help="stopwatch reaction-time standard deviation [s] (default 0.1)")
    p.add_argument("-o", "--output", metavar="TOML", help="write a modes file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p = sub.add_parser("virtual-board", help=COMMANDS["virtual-board"][1])
    p.add_argument("--flash", metavar="FILE", help="persist the board's flash in FILE")
    p.add_argument("--link", metavar="PATH", help="a stable symlink to the pty")
    p.add_argument("--lockstep", action="store_true", help="one 10 ms tick per target frame")
    for name in ("upload", "status", "home", "stream"):
        p = sub.add_parser(name, help=COMMANDS[name][1])
        p.add_argument("--port", help="serial port (default: $FLYINGBELT_PORT)")
        if name == "upload":
            p.add_argument("xml", help="a coefficient file from `flyingbelt design -o`")
        if name == "status":
            p.add_argument("--json", action="store_true", help="machine-readable output")
        if name == "stream":
            p.add_argument("--start", type=float, default=0.0, help="first target [deg]")
            p.add_argument("--to", type=float, default=180.0, help="target to move to [deg]")
            p.add_argument("--hold", type=float, default=10.0, help="seconds to stream [s]")
            p.add_argument("--csv", help="stream these angles [deg] instead, one per 10 ms")
            p.add_argument("--unpaced", action="store_true",
                           help="as fast as acknowledged (a --lockstep virtual board)")
    p = sub.add_parser("reproduce", help=COMMANDS["reproduce"][1])
    p.add_argument("--out", default="out", help="output folder (default out/)")
    p.add_argument("--belt", metavar="FILE", help="belt TOML (default: the paper's belt)")
    p.add_argument("--modes", choices=("model", "paper"), default="model",
                   help="design the shapers from the model's modes (default) or the paper's")
    p.add_argument("--actuator", choices=("stepper", "ideal"), default="stepper",
                   help="the stepper model (default) or the paper's ideal joint")
    p = sub.add_parser("track", help=COMMANDS["track"][1])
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
    p = sub.add_parser("header", help=COMMANDS["header"][1])
    p.add_argument("-o", "--output", metavar="FILE", help="default: stdout")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    func = COMMANDS[args.command][0]
    try:
        return func(args)
    except (ValueError, FileNotFoundError, OSError, RuntimeError) as e:
        print(f"flyingbelt {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
