"""The fleet under load: target latency, frames lost, commands acknowledged, CPU.

N belts (virtual boards, or loopback stand-ins), their agents (in a few processes), one
coordinator streaming 100 Hz targets to every belt on one mosquitto, plus one QoS 1 command
per belt per second.

Latency of a target frame, precisely: from the coordinator's clock stamp (taken just before
its publish call) to the moment the agent has read the board's ``OK T`` reply — the frame is
then in the board's controller. The board uses it at its next 10 ms tick (0-10 ms later, 5 ms
on average: the board's sampling, the same over USB, not counted here). Split in two legs:
*broker leg* (stamp → the agent's paho callback: the coordinator's network thread, TCP,
mosquitto, the agent's network thread) and *board leg* (→ ``OK T``: any wait in the agent's
queue, the serial write, the board, the reply). Same computer, same clock.

Prints p50/p99 of each (median over ``--runs`` runs), frames lost per belt, acknowledged
commands, the CPU of the broker (``/proc/<pid>/stat`` via psutil), agents, boards, coordinator
and the host, and the load average. The baseline, in the same process, each round: the same
pipeline with one belt; ratios against it.

    .venv/bin/python benchmarks/fleet.py          # 20 virtual boards 3×60 s, 100 loopback 30 s
    .venv/bin/python benchmarks/fleet.py --nagle  # the same with Nagle's algorithm left on
    .venv/bin/python benchmarks/fleet.py --belts 20 --seconds 10 --runs 1 --skip-scale
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil
from tqdm import tqdm

from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.fleet import coordinator as coordinator_module
from flyingbelt.fleet.broker import BrokerProcess, free_port, write_broker
from flyingbelt.fleet.client import FleetClient
from flyingbelt.fleet.coordinator import TargetStreamer
from flyingbelt.fleet.sim import grid_installation
from flyingbelt.params import REPO_ROOT


# -- the agent processes ---------------------------------------------------------------------
def agent_worker(spec_file: str) -> None:
    """One agent process (``--agent-worker SPEC``): its belts until SIGTERM, then every
    acknowledged frame's (sent, arrived, acked) times into the spec's ``out`` file."""
    from flyingbelt.fleet import agent as agent_module
    from flyingbelt.fleet.agent import Agent, BeltAgent
    from flyingbelt.fleet.installation import Belt

    spec = json.loads(Path(spec_file).read_text())
    if spec["switch_ms"]:
        sys.setswitchinterval(spec["switch_ms"] * 1e-3)
    if spec["nagle"]:
        agent_module.no_nagle = lambda client: None
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGTERM})
    belts = [BeltAgent(Belt(b["id"], 0.0, 0.0, 0.0, user=b["user"]), b["port"], b["password"])
             for b in spec["belts"]]
    agent = Agent(spec["url"], belts).start()
    signal.sigwait({signal.SIGTERM})
    agent.stop()
    doc = {a.belt.id: {"superseded": a.count.superseded, "stale": a.count.stale,
                       "frames": getattr(a.board, "frames", None),
                       "sent": [s for s, _ in a.count.acks], "acked": [r for _, r in a.count.acks],
                       "arrived": list(a.count.arrived)} for a in belts}
    Path(spec["out"]).write_text(json.dumps(doc))


def start_agents(d: Path, url: str, belts: list[dict], n_procs: int, switch_ms: float,
                 nagle: bool) -> list[subprocess.Popen]:
    procs = []
    for k in range(n_procs):
        spec = {"url": url, "belts": belts[k::n_procs], "out": str(d / f"agent{k}.json"),
                "switch_ms": switch_ms, "nagle": nagle}
        (d / f"spec{k}.json").write_text(json.dumps(spec))
        procs.append(subprocess.Popen(
            [sys.executable, __file__, "--agent-worker", str(d / f"spec{k}.json")],
            env={**os.environ, "PYTHONPATH": str(REPO_ROOT)}, stdout=subprocess.DEVNULL))
    return procs


def cpu_s(procs) -> float:
    total = 0.0
    for p in procs:
        try:
            c = p.cpu_times()  # /proc/<pid>/stat: utime + stime
            total += c.user + c.system
        except psutil.NoSuchProcess:
            pass
    return total


class TimedStreamer(TargetStreamer):
    """The coordinator's streamer, timing each tick (all belts published) and when each
    starts (its sleep's overshoot shows in the start times) [s]."""

    def __init__(self, *a, **kw) -> None:
        super().__init__(*a, **kw)
        self.tick_s: list[float] = []
        self.starts: list[float] = []

    def tick(self) -> None:
        t = time.perf_counter()
        super().tick()
        self.tick_s.append(time.perf_counter() - t)
        self.starts.append(t)


# -- one run ---------------------------------------------------------------------------------
def run(n_belts: int, seconds: float, loopback: bool, n_procs: int, switch_ms: float = 0.0,
        nagle: bool = False, desc: str = "") -> dict:
    d = Path(tempfile.mkdtemp(prefix="fb-bench-"))
    inst = grid_installation(n_belts, d, free_port(), silence_s=2.0)
    files = write_broker(inst, d / "broker", inst.broker.port, secrets_file=d / "secrets.toml",
                         tcp_nodelay=not nagle)
    url = f"mqtt://127.0.0.1:{files.port}"
    broker = BrokerProcess(files).start()
    boards = {} if loopback else {b.id: VirtualBoard(flash=d / f"{b.id}.flash").start()
                                  for b in inst.belts}
    ids = [b.id for b in inst.belts]
    spec = [{"id": b.id, "user": b.user, "password": files.users[b.user],
             "port": "loopback" if loopback else boards[b.id].port} for b in inst.belts]
    n_procs = min(n_procs, n_belts)
    agents = start_agents(d, url, spec, n_procs, switch_ms, nagle)
    if nagle:
        coordinator_module.no_nagle = lambda client: None
    coord = FleetClient(inst, "coordinator", files.users["coordinator"], url).connect()
    load0 = os.getloadavg()[0]
    try:
        deadline = time.monotonic() + 60
        while sum(bool(coord.status.get(b, {}).get("board")) for b in ids) < n_belts:
            if time.monotonic() > deadline:
                raise RuntimeError("not every agent came online within 60 s")
            time.sleep(0.2)
        homed = coord.home(ids, timeout_s=60)
        assert all(r.ok for r in homed), [r for r in homed if not r.ok]
        streamer = TimedStreamer(coord.client, ids).start()
        me = psutil.Process()
        procs = {"broker": [psutil.Process(broker.pid)],
                 "agents": [psutil.Process(a.pid) for a in agents],
                 "boards": [psutil.Process(b.proc.pid) for b in boards.values()],
                 "coordinator": [me]}
        cpu0 = {k: cpu_s(v) for k, v in procs.items()}
        psutil.cpu_percent()
        t0 = time.monotonic()
        pending, n_cmd = [], 0
        with tqdm(total=int(seconds), desc=desc or f"{n_belts} belts", unit="s",
                  leave=False) as bar:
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
        acked = sum(coord.result(req, ev, 10.0) is not None for req, ev in pending)
        time.sleep(0.5)
        st = {} if loopback else {b: coord.command(b, "STATUS") for b in ids}
    finally:
        for a in agents:
            a.terminate()
        for a in agents:
            a.wait(30)
        coord.close()
        for b in boards.values():
            b.stop()
        broker.stop()
    stats = {}
    for k in range(n_procs):
        stats.update(json.loads((d / f"agent{k}.json").read_text()))
    sent, arrived, ackt = (np.concatenate([np.asarray(s[key]) for s in stats.values()])
                           for key in ("sent", "arrived", "acked"))
    if loopback:
        frames = {b: stats[b]["frames"] for b in ids}
    else:
        frames = {b: int(dict(f.split("=", 1) for f in st[b].split("*")[0].split()[2:]
                              if "=" in f)["frames"]) for b in ids}
    lost = np.array([streamer.sent[b] - frames[b] for b in ids])
    return {"belts": n_belts, "loopback": loopback, "seconds": wall, "procs": n_procs,
            "lat": (ackt - sent) * 1e3, "broker_leg": (arrived - sent) * 1e3,
            "board_leg": (ackt - arrived) * 1e3, "tick": np.asarray(streamer.tick_s) * 1e3,
            "tick_late": (np.diff(streamer.starts) - 1.0 / streamer.rate_hz) * 1e3,
            "sent": sum(streamer.sent.values()), "lost": lost,
            "superseded": sum(s["superseded"] for s in stats.values()),
            "stale": sum(s["stale"] for s in stats.values()),
            "commands": len(pending), "acked": acked, "cpu": cpu, "host_cpu": host_cpu,
            "late_ticks": streamer.late_ticks, "load": (load0 + os.getloadavg()[0]) / 2}


# -- reporting -------------------------------------------------------------------------------
def pct(runs: list[dict], key: str, q: float) -> float:
    """The median over runs of each run's q-th percentile of ``key`` [ms]."""
    return float(np.median([np.percentile(r[key], q) for r in runs]))


def report(runs: list[dict], base: list[dict] | None = None) -> None:
    r0 = runs[0]
    kind = "loopback stand-ins" if r0["loopback"] else "virtual boards (the firmware core)"
    print(f"\n{r0['belts']} belts, {kind}, agents in {r0['procs']} processes, "
          f"{len(runs)}×{r0['seconds']:.0f} s of 100 Hz targets (medians over runs; "
          f"load average {np.median([r['load'] for r in runs]):.1f} on "
          f"{psutil.cpu_count()} cores):")
    for key, name in (("lat", "coordinator → board OK T"), ("broker_leg", "  broker leg"),
                      ("board_leg", "  board leg"), ("tick", "coordinator tick (all belts)"),
                      ("tick_late", "tick interval − 10 ms")):
        line = (f"  {name:29s} p50 {pct(runs, key, 50):6.2f} ms, p99 {pct(runs, key, 99):6.2f} "
                f"ms, max {np.median([r[key].max() for r in runs]):6.1f} ms")
        if base is not None and key == "lat":
            line += (f"  (1-belt baseline p50 {pct(base, key, 50):.2f}, p99 "
                     f"{pct(base, key, 99):.2f} ms: ×{pct(runs, key, 50) / pct(base, key, 50):.1f}"
                     f", ×{pct(runs, key, 99) / pct(base, key, 99):.1f})")
        print(line)
    if len(runs) > 1:
        print("  per run, p99 at the load average: " + ", ".join(
            f"{np.percentile(r['lat'], 99):.1f} ms at {r['load']:.1f}" for r in runs))
    lost = np.concatenate([r["lost"] for r in runs])
    sent = sum(r["sent"] for r in runs)
    print(f"  p99 ≤ 20 ms in {sum(np.percentile(r['lat'], 99) <= 20 for r in runs)}/{len(runs)} "
          f"runs; frames sent {sent}, lost per belt and run: median {np.median(lost):.0f}, "
          f"max {lost.max()} ({100 * lost.sum() / max(sent, 1):.2f} %; replaced by a newer frame "
          f"in the agent {sum(r['superseded'] for r in runs)}, too late "
          f"{sum(r['stale'] for r in runs)}); coordinator late ticks "
          f"{sum(r['late_ticks'] for r in runs)}")
    print(f"  QoS 1 commands acknowledged: {sum(r['acked'] for r in runs)}/"
          f"{sum(r['commands'] for r in runs)}")
    cpu = {k: np.median([r["cpu"][k] for r in runs]) for k in r0["cpu"]}
    print("  CPU [% of one core]: " + ", ".join(f"{k} {100 * v:.0f}" for k, v in cpu.items())
          + f"; host {np.median([r['host_cpu'] for r in runs]):.0f} % of all cores")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--belts", type=int, default=20)
    p.add_argument("--seconds", type=float, default=60.0)
    p.add_argument("--runs", type=int, default=3, help="runs of --belts (and of the baseline)")
    p.add_argument("--agent-procs", type=int, default=os.cpu_count() or 2, help="agent "
                   "processes, belts shared round-robin (default: one per core)")
    p.add_argument("--switch-ms", type=float, default=0.0, help="the agents' GIL switch "
                   "interval [ms] (0: Python's default, 5 ms)")
    p.add_argument("--nagle", action="store_true", help="leave Nagle's algorithm on (broker "
                   "and clients), for comparison")
    p.add_argument("--scale-belts", type=int, default=100)
    p.add_argument("--scale-seconds", type=float, default=30.0)
    p.add_argument("--skip-scale", action="store_true")
    p.add_argument("--agent-worker", metavar="SPEC", help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.agent_worker:
        return agent_worker(a.agent_worker)
    opts = {"switch_ms": a.switch_ms, "nagle": a.nagle}
    base, runs = [], []
    for k in range(a.runs):
        base.append(run(1, min(a.seconds, 20.0), False, 1, **opts, desc=f"baseline {k + 1}"))
        runs.append(run(a.belts, a.seconds, False, a.agent_procs, **opts,
                        desc=f"{a.belts} belts, run {k + 1}/{a.runs}"))
    report(base)
    report(runs, base)
    if not a.skip_scale:
        report([run(a.scale_belts, a.scale_seconds, True, a.agent_procs, **opts)])


if __name__ == "__main__":
    main()
