"""``flyingbelt modes``: the belt's modes from the model."""

from __future__ import annotations

import json

from flyingbelt.cli.common import add_belt, belt_from
from flyingbelt.units import rad2deg


def cmd_modes(args) -> int:
    from flyingbelt.model.linear import linearize

    lin = linearize(belt_from(args))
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


def register(sub) -> None:
    p = sub.add_parser("modes", help="the belt's modes: omega [rad/s], f [Hz], xi, name")
    add_belt(p)
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=cmd_modes)
