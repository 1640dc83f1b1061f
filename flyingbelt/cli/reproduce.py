"""``flyingbelt reproduce``: the paper's PTP comparison end to end (the main job)."""

from __future__ import annotations

import math

from flyingbelt.cli.common import add_belt, belt_from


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
    from flyingbelt.moves.paper_row import add_move_aware_row
    from flyingbelt.shaping import paper_modes
    from flyingbelt.shaping.coeffs import save_xml

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    belt = belt_from(args)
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
    add_move_aware_row(belt, sc, modes, results, shapers)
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


def register(sub) -> None:
    p = sub.add_parser("reproduce", help="the paper's PTP comparison end to end (the main job)")
    p.add_argument("--out", default="out", help="output folder (default out/)")
    add_belt(p)
    p.add_argument("--modes", choices=("model", "paper"), default="model",
                   help="design the shapers from the model's modes (default) or the paper's")
    p.add_argument("--actuator", choices=("stepper", "ideal"), default="stepper",
                   help="the stepper model (default) or the paper's ideal joint")
    p.set_defaults(func=cmd_reproduce)
