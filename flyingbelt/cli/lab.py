"""``flyingbelt lab``: the engineers' workbook (``notebooks/``) in JupyterLab, on this computer.

The server listens on 127.0.0.1 only (a token in the printed URL, as Jupyter does); its
kernels import the ``flyingbelt`` of this checkout and draw figures inline.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import flyingbelt

#: The checkout's root: the package's parent folder.
ROOT = Path(flyingbelt.__file__).resolve().parents[1]


def notebooks_dir(root: Path = ROOT) -> Path:
    """``root/notebooks``; a clear error when the package is not run from a checkout."""
    path = root / "notebooks"
    if not path.is_dir():
        raise FileNotFoundError(f"no workbook at {path}: `flyingbelt lab` runs from a checkout "
                                "of the repository (the notebooks are not part of the package)")
    return path


def lab_command(notebooks: Path, port: int | None = None, open_browser: bool = True
                ) -> list[str]:
    """The JupyterLab command line: this Python, loopback only, rooted at ``notebooks``."""
    cmd = [sys.executable, "-m", "jupyterlab", "--ServerApp.ip=127.0.0.1",
           f"--ServerApp.root_dir={notebooks}"]
    if port is not None:
        cmd.append(f"--ServerApp.port={port}")
        cmd.append("--ServerApp.port_retries=0")  # the port asked for, or a clear error
    if not open_browser:
        cmd.append("--no-browser")
    if hasattr(os, "geteuid") and os.geteuid() == 0:  # containers, CI: Jupyter refuses root
        cmd.append("--allow-root")
    return cmd


def lab_env(root: Path = ROOT, environ: dict[str, str] | None = None) -> dict[str, str]:
    """The server's (and its kernels') environment: this checkout first on ``PYTHONPATH``, and
    no ``MPLBACKEND`` (``./run.sh`` sets Agg for scripts; in a kernel it would hide every
    figure)."""
    env = dict(os.environ if environ is None else environ)
    env.pop("MPLBACKEND", None)
    env["PYTHONPATH"] = os.pathsep.join([str(root), *filter(None, [env.get("PYTHONPATH")])])
    return env


def cmd_lab(args) -> int:
    if importlib.util.find_spec("jupyterlab") is None:
        raise RuntimeError("JupyterLab is not installed in this environment: "
                           f"{sys.executable} -m pip install -r environment.txt")
    if args.port is not None and not 0 < args.port < 65536:
        raise ValueError(f"--port must be in 1..65535, got {args.port}")
    cmd = lab_command(notebooks_dir(), args.port, open_browser=not args.no_browser)
    print(f"JupyterLab on 127.0.0.1, workbook {notebooks_dir()} (Ctrl-C twice to stop)",
          file=sys.stderr, flush=True)
    os.execve(cmd[0], cmd, lab_env())  # replaces this process: Ctrl-C goes to Jupyter
    return 0  # not reached


def register(sub) -> None:
    p = sub.add_parser("lab", help="open the workbook (notebooks/) in JupyterLab on 127.0.0.1")
    p.add_argument("--port", type=int, default=None,
                   help="port to listen on (default: Jupyter's, 8888 or the next free one)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.set_defaults(func=cmd_lab)
