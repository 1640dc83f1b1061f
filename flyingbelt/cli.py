"""``flyingbelt <verb>``: the command line for engineers and installers.

Degrees appear only here and in files/plots; everything inside is SI and radians.
"""

from __future__ import annotations

import argparse
import json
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


COMMANDS: dict[str, tuple[Callable, str]] = {
    "modes": (cmd_modes, "the belt's modes: omega [rad/s], f [Hz], xi, name"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="flyingbelt", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("modes", help=COMMANDS["modes"][1])
    p.add_argument("--belt", metavar="FILE", help="belt TOML (default: the paper's belt)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    func = COMMANDS[args.command][0]
    try:
        return func(args)
    except (ValueError, FileNotFoundError) as e:
        print(f"flyingbelt {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
