"""``flyingbelt lab``: JupyterLab on the workbook, reachable on 127.0.0.1 only, kernels that
import this checkout and draw figures inline."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import psutil
import pytest

from flyingbelt.cli import build_parser
from flyingbelt.cli.lab import ROOT, lab_env, notebooks_dir

pytest.importorskip("jupyterlab")

CLI = "import sys; from flyingbelt.cli import main; sys.exit(main(sys.argv[1:]))"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str, token: str):
    req = urllib.request.Request(url, headers={"Authorization": f"token {token}"})
    with urllib.request.urlopen(req, timeout=5) as r:
        return json.load(r)


def _wait_for(url: str, token: str, proc: subprocess.Popen, timeout_s: float = 180.0):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        assert proc.poll() is None, proc.stderr.read().decode(errors="replace")[-2000:]
        try:
            return _get(url, token)
        except OSError:
            time.sleep(0.3)
    raise AssertionError(f"JupyterLab did not answer {url} in {timeout_s} s")


def test_lab_serves_the_workbook_on_loopback_only(tmp_path):
    port, token = _free_port(), "flyingbelt-test-token"
    env = lab_env()
    env["JUPYTER_TOKEN"] = token
    env["JUPYTER_CONFIG_DIR"] = str(tmp_path)  # no user configuration
    proc = subprocess.Popen([sys.executable, "-c", CLI, "lab", "--no-browser", "--port",
                             str(port)], env=env, cwd="/", stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    try:
        listing = _wait_for(f"http://127.0.0.1:{port}/api/contents", token, proc)
        names = {c["name"] for c in listing["content"]}
        expected = {p.name for p in Path(ROOT, "notebooks").glob("*.ipynb")}
        assert expected and names >= expected
        nb = _get(f"http://127.0.0.1:{port}/api/contents/04_shaper_tuning.ipynb", token)
        assert nb["type"] == "notebook" and nb["content"]["cells"]
        listening = {c.laddr for p in [psutil.Process(proc.pid)]
                     for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}
        assert listening and all(a.ip == "127.0.0.1" for a in listening), listening
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def test_lab_kernels_import_this_checkout_and_draw_inline():
    from jupyter_client.manager import start_new_kernel

    env = lab_env(environ={"MPLBACKEND": "Agg", "PYTHONPATH": "/elsewhere",
                           "PATH": "/usr/bin:/bin", "HOME": str(Path.home())})
    assert env["PYTHONPATH"].split(":")[0] == str(ROOT)
    km, kc = start_new_kernel(kernel_name="python3", env=env, cwd=str(notebooks_dir()))
    try:
        out = []
        kc.execute_interactive(
            "import flyingbelt, matplotlib.pyplot as plt\n"
            "print(flyingbelt.__file__, plt.get_backend())",
            output_hook=lambda m: out.append(m["content"].get("text", "")), timeout=180)
        path, backend = "".join(out).split()
        assert Path(path).resolve().parents[1] == ROOT
        assert "inline" in backend, backend
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def test_lab_refuses_a_bad_port_and_a_missing_workbook(tmp_path):
    args = build_parser().parse_args(["lab", "--port", "70000"])
    with pytest.raises(ValueError, match=r"--port must be in 1\.\.65535"):
        args.func(args)
    with pytest.raises(FileNotFoundError, match="no workbook at"):
        notebooks_dir(tmp_path)
