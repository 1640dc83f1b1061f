"""The fleet under load: N belts (virtual boards, or loopback stand-ins), their agents (in a few
processes), one coordinator streaming 100 Hz targets to every belt on one mosquitto, plus one
QoS 1 command per belt per second. Prints target latency (coordinator → the board's OK T),
frames lost per belt, acknowledged commands, and the CPU of the broker, agents, coordinator
and host. The baseline in the same process: the same target frame over the serial link alone.

    .venv/bin/python benchmarks/fleet.py          # 20 virtual boards 60 s, 100 loopback 30 s
    .venv/bin/python benchmarks/fleet.py --belts 20 --seconds 10 --skip-scale
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil
from tqdm import tqdm

from flyingbelt.device import BeltClient
from flyingbelt.device.client import angles_for_move
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.fleet.broker import BrokerProcess, free_port, write_broker
from flyingbelt.fleet.client import FleetClient
from flyingbelt.fleet.coordinator import TargetStreamer
from flyingbelt.fleet.sim import grid_installation
from flyingbelt.params import REPO_ROOT


def serial_baseline(n_frames: int = 2000) -> np.ndarray:
    """Round trips of one T frame over the pty to a real-time virtual board [ms]."""
    with VirtualBoard() as board, BeltClient(board.port) as belt:
        belt.home()
        out = []
        for a in angles_for_move(0.0, 30.0, n_frames / 100.0):
            t = time.perf_counter()
            belt.target(float(a))
            out.append((time.perf_counter() - t) * 1e3)
            time.sleep(max(0.0, 0.01 - (time.perf_counter() - t)))
    return np.asarray(out)


def cpu_s(procs) -> float:
    total = 0.0
    for p in procs:
        try:
            c = p.cpu_times()
            total += c.user + c.system
        except psutil.NoSuchProcess:
            pass
    return total


def run(n_belts: int, seconds: float, loopback: bool, n_agent_procs: int) -> dict:
    d = Path(tempfile.mkdtemp(prefix="fb-bench-"))
    inst = grid_installation(n_belts, d, free_port(), silence_s=2.0)
    files = write_broker(inst, d / "broker", inst.broker.port, secrets_file=d / "secrets.toml")
    broker = BrokerProcess(files).start()
    boards = {} if loopback else {b.id: VirtualBoard(flash=d / f"{b.id}.flash").start()
                                  for b in inst.belts}
    ids = [b.id for b in inst.belts]
    groups = [ids[k::n_agent_procs] for k in range(n_agent_procs)]
    env = {**os.environ, "FLYINGBELT_SECRETS": str(d / "secrets.toml"),
           "PYTHONPATH": str(REPO_ROOT)}
    agents = []
    for k, group in enumerate(groups):
        args = [sys.executable, "-c", "from flyingbelt.cli import main; main()", "agent",
                "--broker", f"mqtt://127.0.0.1:{files.port}", "--stats", str(d / f"st{k}.json")]
        for b in group:
            args += ["--belt", b, "--port", "loopback" if loopback else boards[b].port]
        agents.append(subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL))
    coord = FleetClient(inst, "coordinator", files.users["coordinator"],
                        f"mqtt://127.0.0.1:{files.port}").connect()
    try:
        deadline = time.monotonic() + 30
        while sum(bool(coord.status.get(b, {}).get("board")) for b in ids) < n_belts:
            if time.monotonic() > deadline:
                raise RuntimeError("not every agent came online within 30 s")
            time.sleep(0.2)
        homed = coord.home(ids, timeout_s=60)
        assert all(r.ok for r in homed), [r for r in homed if not r.ok]
        streamer = TargetStreamer(coord.client, ids).start()
        me = psutil.Process()
        procs = {"broker": [psutil.Process(broker.pid)],
                 "agents": [psutil.Process(a.pid) for a in agents],
                 "boards": [psutil.Process(b.proc.pid) for b in boards.values()],
                 "coordinator": [me]}
        cpu0 = {k: cpu_s(v) for k, v in procs.items()}
        psutil.cpu_percent()
        t0 = time.monotonic()
        pending, n_cmd = [], 0
        with tqdm(total=int(seconds), desc=f"{n_belts} belts", unit="s") as bar:
            while (el := time.monotonic() - t0) < seconds:
                for i, b in enumerate(ids):  # what vision would send: slow turns, 10 Hz
                    streamer.set(b, math.radians(60.0 * math.sin(0.3 * el + i)))
                if int(el) >= n_cmd:  # one QoS 1 command to every belt each second
                    pending += [coord.send(b, ("IDLE", "0.000", "2.000")) for b in ids]
                    n_cmd += 1
                    bar.update(1)
                time.sleep(0.1)
        streamer.stop()
        wall = time.monotonic() - t0
        host_cpu = psutil.cpu_percent()
        cpu = {k: (cpu_s(v) - cpu0[k]) / wall for k, v in procs.items()}
        acked = sum(coord.result(req, ev, 5.0) is not None for req, ev in pending)
        time.sleep(0.5)
        st = {b: coord.command(b, "STATUS") for b in ids}
    finally:
        for a in agents:
            a.terminate()
        for a in agents:
            a.wait(10)
        coord.close()
        for b in boards.values():
            b.stop()
        broker.stop()
    stats = {}
    for k in range(n_agent_procs):
        stats.update(json.loads((d / f"st{k}.json").read_text()))
    lat = np.concatenate([np.asarray(s["latencies_ms"]) for s in stats.values()])
    frames = {b: int(dict(f.split("=", 1) for f in st[b].split("*")[0].split()[2:]
                          if "=" in f)["frames"]) for b in ids}
    lost = np.array([streamer.sent[b] - frames[b] for b in ids])
    return {"belts": n_belts, "loopback": loopback, "seconds": wall, "lat": lat,
            "sent": sum(streamer.sent.values()), "lost": lost,
            "superseded": sum(s["superseded"] for s in stats.values()),
            "stale": sum(s["stale"] for s in stats.values()),
            "commands": len(pending), "acked": acked, "cpu": cpu, "host_cpu": host_cpu,
            "late_ticks": streamer.late_ticks}


def report(r: dict) -> None:
    kind = "loopback stand-ins" if r["loopback"] else "virtual boards (the firmware core)"
    lat = r["lat"]
    print(f"\n{r['belts']} belts, {kind}, {r['seconds']:.0f} s of 100 Hz targets:")
    print(f"  target latency coordinator → board OK T: p50 {np.percentile(lat, 50):.2f} ms, "
          f"p99 {np.percentile(lat, 99):.2f} ms, max {lat.max():.1f} ms ({lat.size} frames)")
    lost = r["lost"]
    print(f"  frames sent {r['sent']}, lost per belt: median {np.median(lost):.0f}, "
          f"max {lost.max()} ({100 * lost.sum() / max(r['sent'], 1):.2f} %; of them replaced "
          f"by a newer frame in the agent's queue {r['superseded']}, too late {r['stale']}); "
          f"coordinator late ticks {r['late_ticks']}")
    print(f"  QoS 1 commands acknowledged: {r['acked']}/{r['commands']}")
    c = r["cpu"]
    print("  CPU [% of one core]: " + ", ".join(f"{k} {100 * v:.0f}" for k, v in c.items())
          + f"; host {r['host_cpu']:.0f} % of all {psutil.cpu_count()} cores")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--belts", type=int, default=20)
    p.add_argument("--seconds", type=float, default=60.0)
    p.add_argument("--scale-belts", type=int, default=100)
    p.add_argument("--scale-seconds", type=float, default=30.0)
    p.add_argument("--agent-procs", type=int, default=2)
    p.add_argument("--skip-scale", action="store_true")
    a = p.parse_args()
    base = serial_baseline()
    print(f"baseline, one T frame over the serial link alone: p50 {np.median(base):.2f} ms, "
          f"p99 {np.percentile(base, 99):.2f} ms")
    r = run(a.belts, a.seconds, False, a.agent_procs)
    report(r)
    print(f"  MQTT path / serial alone, p50: {np.median(r['lat']) / np.median(base):.1f}×")
    if not a.skip_scale:
        report(run(a.scale_belts, a.scale_seconds, True, max(a.agent_procs, 4)))
    print(f"\nload average while measuring: {os.getloadavg()[0]:.1f} (2 cores shared)")


if __name__ == "__main__":
    main()
