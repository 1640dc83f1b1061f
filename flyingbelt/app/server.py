"""Serve the installer notebook with Voilà on 127.0.0.1 (the CLI, the tests and the benchmark
all start it here)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

from flyingbelt.params import REPO_ROOT

NOTEBOOK = REPO_ROOT / "notebooks" / "08_installer.ipynb"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port: int, timeout_s: float, proc: subprocess.Popen | None = None) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"Voilà exited with code {proc.returncode} before serving")
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return
        except OSError:
            time.sleep(0.1)
    raise RuntimeError(f"Voilà did not listen on port {port} within {timeout_s:g} s")


def start(port: int | None = None, settings: str | Path | None = None,
          env: dict | None = None, log: Path | None = None, timeout_s: float = 60.0,
          notebook: Path = NOTEBOOK) -> tuple[subprocess.Popen, str]:
    """Start Voilà on the installer notebook (or another); returns (process, URL) once it
    listens."""
    port = port or free_port()
    child = {**os.environ, **(env or {})}
    child["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO_ROOT),
                                                       child.get("PYTHONPATH", "")) if p)
    child.setdefault("MPLBACKEND", "Agg")
    if settings is not None:
        child["FLYINGBELT_APP_DIR"] = str(settings)
    args = [sys.executable, "-m", "voila", str(notebook), "--no-browser", f"--port={port}",
            "--Voila.ip=127.0.0.1", "--show_tracebacks=False"]
    out = open(log, "w") if log is not None else subprocess.DEVNULL  # noqa: SIM115
    proc = subprocess.Popen(args, env=child, stdout=out, stderr=subprocess.STDOUT,
                            cwd=str(Path(notebook).parent))
    try:
        wait_for_port(port, timeout_s, proc)
    except RuntimeError:
        stop(proc)
        raise
    return proc, f"http://127.0.0.1:{port}/"


def stop(proc: subprocess.Popen, timeout_s: float = 10.0) -> None:
    """Stop Voilà (it shuts its kernels down, which stop their simulated boards)."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout_s)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
