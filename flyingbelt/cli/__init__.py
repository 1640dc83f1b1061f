"""``flyingbelt <verb>``: the command line for engineers and installers.

One module per verb group, each a thin layer over the package; each has ``register(sub)``,
which adds its verbs. Degrees appear only here and in files/plots; everything inside is SI
and radians.
"""

from __future__ import annotations

import argparse
import sys

from flyingbelt.cli import app, design, device, fleet, identify, lab, model, reproduce, track
from flyingbelt.cli import twin as twin_cli

GROUPS = (reproduce, model, design, identify, device, track, app, fleet, lab, twin_cli)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="flyingbelt", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for group in GROUPS:
        group.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, OSError, RuntimeError) as e:
        print(f"flyingbelt {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
