"""``flyingbelt design`` and ``header``: input shapers → coefficient files."""

from __future__ import annotations

import json
import sys

from flyingbelt.device.compat import warn_board_compatibility
from flyingbelt.params import REPO_ROOT

ORDERS = {"zv": 0, "zvd": 1, "zvdd": 2}
#: ``--classic`` names → the classic shapers' names in ``flyingbelt.shaping.classic``
CLASSIC = {"zv": "zv", "mzv": "mzv", "zvd": "zvd", "zvdd": "zvdd", "ei": "ei",
           "2hei": "2hump_ei", "3hei": "3hump_ei"}
#: options that choose an optimised design, meaningless with ``--classic``
OPTIMISED_ONLY = (("order", "--order"), ("time_optimal", "--time-optimal"), ("bands", "--bands"),
                  ("max_turn", "--max-turn"))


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


def _classic(args, sf_given: bool):
    """The named classic shaper at the one mode, digitized onto the Ts grid (each impulse split
    between its two neighbouring taps, keeping the sum and the delay)."""
    from flyingbelt.shaping import Shaper, classic_shaper
    from flyingbelt.shaping.synthesis import check_design_inputs

    for attr, flag in OPTIMISED_ONLY:
        if getattr(args, attr) not in (None, False):
            raise ValueError(f"--classic {args.classic} cannot be combined with {flag}")
    if sf_given:
        raise ValueError(f"--classic {args.classic} cannot be combined with --sf "
                         "(a classic shaper has no smoothing factor)")
    modes = _design_modes(args)
    if len(modes) != 1:
        raise ValueError(f"--classic {args.classic} shapes one mode; got {len(modes)} "
                         "(give one --omega and one --xi)")
    m = modes[0]
    check_design_inputs(modes, args.ts)
    shaper = classic_shaper(CLASSIC[args.classic], m.omega, m.xi, args.ts)
    return Shaper(shaper.taps, args.ts, modes, shaper.kind)


def _weights(belt: str | None, modes) -> tuple[float, ...] | None:
    """The modes' participations in α − ε2 from the belt's linear model (None: no belt)."""
    if belt is None:
        return None
    from flyingbelt.model.linear import linearize
    from flyingbelt.moves.deflection import participations
    from flyingbelt.params import load_belt

    return participations(linearize(load_belt(belt)), modes)


def _strategy(args) -> int:
    """``--strategy NAME``: the move-aware strategy (or one shaper) as a coefficient file."""
    from flyingbelt.device.follower_needs import needs_quantised_follower
    from flyingbelt.device.strategies import build_strategy
    from flyingbelt.device.strategy_files import edges_steps, save_strategy, strategy_problems
    from flyingbelt.units import DEG

    for attr, flag in (*OPTIMISED_ONLY, ("classic", "--classic")):
        if getattr(args, attr) not in (None, False):
            raise ValueError(f"--strategy {args.strategy} cannot be combined with {flag}")
    modes = _swing_named(_design_modes(args))
    strategy = build_strategy(args.strategy, modes, args.ts, 0.15 if args.sf is None else args.sf,
                              _weights(args.belt, modes))
    if args.output:
        save_strategy(strategy, args.output)
    for j, s in enumerate(strategy.shapers):  # each class must fit the board, as one shaper
        warn_board_compatibility(s, f"{args.output or 'this strategy'} (class {j + 1})")
    for p in strategy_problems(strategy):
        print(f"warning: {args.output or 'this strategy'} cannot be uploaded to the board: {p}",
              file=sys.stderr)
    if needs_quantised_follower(strategy):
        print(f"note: {args.output or 'this strategy'} needs firmware 0.3.0 or later (HELLO says "
              "follower=quantised): an older board refuses it", file=sys.stderr)
    edges = [e / DEG for e in strategy.edges_rad]
    if args.json:
        print(json.dumps({"strategy": strategy.name, "ts_s": strategy.ts_s,
                          "edges_deg": edges, "edges_steps": edges_steps(strategy),
                          "classes": [{"kind": s.kind, "n": s.n, "duration_s": s.duration_s}
                                      for s in strategy.shapers],
                          "taps_per_tick": strategy.taps_per_tick}))
        return 0
    print(f"{strategy.name} strategy, Ts = {1e3 * strategy.ts_s:g} ms, "
          f"{len(strategy.shapers)} class(es), {strategy.taps_per_tick} taps per tick")
    bounds = [0.0, *edges]
    for j, s in enumerate(strategy.shapers):
        upto = f"{bounds[j]:g}..{edges[j]:g} deg" if j < len(edges) else f"> {bounds[j]:g} deg"
        print(f"  class {j + 1}: moves {upto if edges else 'of every size'}: {s.kind}, "
              f"n = {s.n} taps, duration {s.duration_s:.2f} s")
    if args.output:
        print(f"  written: {args.output}")
    return 0


def cmd_design(args) -> int:
    from flyingbelt.shaping import design, design_time_optimal
    from flyingbelt.shaping.coeffs import save_xml
    from flyingbelt.shaping.turns import design_for_turns, swing_omegas, worst_turn_residual
    from flyingbelt.units import DEG

    if args.belt is not None and args.strategy != "move_aware_gentle":
        raise ValueError("--belt weighs the gentle class's deflection: it goes with "
                         "--strategy move_aware_gentle only")
    if args.strategy:
        return _strategy(args)
    worst = None
    sf = 0.15 if args.sf is None else args.sf
    if args.classic:
        shaper = _classic(args, args.sf is not None)
        modes = shaper.modes
    elif args.max_turn is not None:
        modes = _design_modes(args)
        shaper = design_for_turns(_swing_named(modes), args.ts, sf,
                                  args.max_turn * DEG, time_optimal=args.time_optimal)
        modes = shaper.modes  # the turn nodes are conditions of the shaper too
        worst = worst_turn_residual(shaper, swing_omegas(modes), args.max_turn * DEG)
    elif args.time_optimal:
        modes = _design_modes(args)
        shaper = design_time_optimal(modes, args.ts)
    else:
        modes = _design_modes(args)
        shaper = design(modes, args.ts, sf, use_bands=args.bands)
    if args.output:
        save_xml(shaper, args.output)
    warn_board_compatibility(shaper, args.output)  # still written: other boards, other uses
    residual = shaper.residual_at_modes()
    if args.json:
        print(json.dumps({"n_min": shaper.n_min, "n": shaper.n, "ts_s": shaper.ts_s,
                          "s_f": shaper.s_f, "duration_s": shaper.duration_s,
                          "h2_norm_sq": shaper.h2_norm_sq,
                          "residual": dict(zip([m.name for m in modes], residual, strict=True)),
                          "turn_residual": worst, "taps": shaper.taps.tolist()}))
        return 0
    if shaper.n_min is None:  # a classic shaper
        print(f"{shaper.kind} shaper (classic, digitized), Ts = {1e3 * shaper.ts_s:g} ms")
        print(f"  n = {shaper.n} taps, duration {shaper.duration_s:.2f} s, "
              f"||h||^2 = {shaper.h2_norm_sq:.6g}")
    else:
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


def cmd_header(args) -> int:
    from pathlib import Path

    from flyingbelt.device.strategy_files import load_coefficients, strategy_c_header
    from flyingbelt.io import atomic_write_text

    text = strategy_c_header(load_coefficients(args.strategy))
    if args.output:
        atomic_write_text(Path(args.output), text)
    else:
        sys.stdout.write(text)
    return 0


def register(sub) -> None:
    p = sub.add_parser("design",
                       help="design an input shaper (time-optimal LP, then H2 QP) -> XML")
    p.add_argument("--omega", type=float, nargs="+", metavar="RAD_S", help="modal frequencies")
    p.add_argument("--xi", type=float, nargs="+", help="damping ratios (one, or one per mode)")
    p.add_argument("--modes", metavar="FILE", help="a modes file (from `flyingbelt identify`)")
    p.add_argument("--order", choices=list(ORDERS), help="robustness order (default zvd)")
    p.add_argument("--ts", type=float, default=0.01, help="sampling period [s] (default 0.01)")
    p.add_argument("--sf", type=float, help="smoothing factor in [0, 1] (default 0.15)")
    p.add_argument("--time-optimal", action="store_true", help="the LP shaper, no smoothing")
    p.add_argument("--bands", action="store_true",
                   help="robust over each mode's uncertainty band (from a modes file)")
    p.add_argument("--max-turn", type=float, metavar="DEG",
                   help="turn-robust: add turn nodes so that moves up to DEG leave (almost) no "
                        "swing (the lowest mode is the swing unless one is named swing)")
    p.add_argument("--classic", choices=list(CLASSIC),
                   help="a classic shaper for one mode (--omega, --xi) instead of the optimised "
                        "design, digitized onto the Ts grid (ei, 2hei, 3hei: extra-insensitive, "
                        "5 %% tolerance, exact for any damping)")
    p.add_argument("--strategy", choices=["h2", "h2_turns", "move_aware", "move_aware_direct",
                                          "move_aware_minimax", "move_aware_gentle",
                                          "move_aware_swift"],
                   help="a move-aware strategy instead of one shaper: each target increment "
                        "goes by its size to one of its shapers (h2, h2_turns: one shaper for "
                        "every move; move_aware, move_aware_direct, move_aware_minimax, "
                        "move_aware_gentle (the board's default), move_aware_swift (every "
                        "move settles, 180 deg in 5.4 s): H2 up to 60 deg, a turn-robust class "
                        "above)")
    p.add_argument("--belt", metavar="TOML",
                   help="with --strategy move_aware_gentle: the belt whose model weighs each "
                        "mode's deflection (default: every mode alike)")
    p.add_argument("-o", "--output", metavar="XML", help="write the coefficient file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_design)
    p = sub.add_parser("header", help="the firmware's built-in default "
                                      "(firmware/core/default_strategy.h) from a coefficient file")
    p.add_argument("-o", "--output", metavar="FILE", help="default: stdout")
    p.add_argument("--strategy", metavar="XML",
                   default=str(REPO_ROOT / "data" / "default_strategy.xml"),
                   help="a strategy or shaper file (default: %(default)s)")
    p.set_defaults(func=cmd_header)
