"""``flyingbelt identify``: the belt's modes from a log."""

from __future__ import annotations

import json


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


def register(sub) -> None:
    p = sub.add_parser("identify",
                       help="the belt's modes from a period log or a time-series log")
    p.add_argument("log", help="CSV: 'mode,cycles,seconds' or 't,<signal>,...' (degrees)")
    p.add_argument("--signal", action="append", help="only this signal (repeatable)")
    p.add_argument("--max-modes", type=int, default=3, help="per signal (default 3)")
    p.add_argument("--reaction-sd", type=float, default=0.1,
                   help="stopwatch reaction-time standard deviation [s] (default 0.1)")
    p.add_argument("-o", "--output", metavar="TOML", help="write a modes file")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_identify)
