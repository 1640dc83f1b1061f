"""What several verb groups share: the belt file, the serial port."""

from __future__ import annotations

import argparse
import os

from flyingbelt.params import load_belt


def belt_from(args):
    return load_belt(args.belt)


def port_from(args) -> str:
    port = args.port or os.environ.get("FLYINGBELT_PORT", "")
    if not port:
        raise ValueError("no port: give --port or set FLYINGBELT_PORT "
                         "(`flyingbelt virtual-board` prints one)")
    return port


def add_belt(p: argparse.ArgumentParser) -> None:
    p.add_argument("--belt", metavar="FILE", help="belt TOML (default: the paper's belt)")


def add_port(p: argparse.ArgumentParser) -> None:
    p.add_argument("--port", help="serial port (default: $FLYINGBELT_PORT)")
