"""A fleet on this computer: a broker on a free loopback port, virtual boards, their agents.

For the demo (``flyingbelt fleet simulate``), the tests and ``benchmarks/fleet.py``:

    with SimFleet(n_belts=3, lockstep=True, directory=tmp) as fleet:
        with fleet.client() as c:
            c.home(["1", "2", "3"])
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import replace
from pathlib import Path

from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.fleet.agent import Agent, BeltAgent
from flyingbelt.fleet.broker import BrokerFiles, BrokerProcess, free_port, write_broker
from flyingbelt.fleet.client import FleetClient
from flyingbelt.fleet.installation import Belt, Broker, Installation


def grid_installation(n_belts: int, directory: Path, port: int, silence_s: float = 2.0,
                      spacing_m: float = 1.5) -> Installation:
    cols = max(1, math.ceil(math.sqrt(n_belts)))
    belts = tuple(Belt(str(k + 1), spacing_m * (k % cols), spacing_m * (k // cols), 0.0)
                  for k in range(n_belts))
    belts = tuple(replace(b, user=f"belt-{b.id}") for b in belts)
    broker = Broker(port=port, secrets=str(directory / "secrets.toml"))
    return Installation(belts, (), broker, silence_s)


class SimFleet:
    def __init__(self, n_belts: int = 3, lockstep: bool = False,
                 directory: str | Path | None = None,
                 silence_s: float = 2.0, inst: Installation | None = None,
                 agents: bool = True, keep_latencies: bool = True,
                 verbose_log: bool = True) -> None:
        self._tmp = None if directory else tempfile.TemporaryDirectory(prefix="fb-fleet-")
        self.dir = Path(directory or self._tmp.name)
        self.dir.mkdir(parents=True, exist_ok=True)
        port = free_port()
        if inst is None:
            inst = grid_installation(n_belts, self.dir, port, silence_s)
        else:
            inst = replace(inst, broker=replace(inst.broker, port=port,
                                                secrets=str(self.dir / "secrets.toml")))
        self.inst = inst
        self.lockstep, self.with_agents = lockstep, agents
        self.keep_latencies = keep_latencies
        self.files: BrokerFiles = write_broker(inst, self.dir / "broker", port,
                                               secrets_file=self.dir / "secrets.toml",
                                               verbose_log=verbose_log)
        self.broker = BrokerProcess(self.files)
        self.boards: dict[str, VirtualBoard] = {}
        self.agent: Agent | None = None

    @property
    def url(self) -> str:
        return f"mqtt://127.0.0.1:{self.files.port}"

    def password(self, user: str) -> str:
        return self.files.users[user]

    def make_belt_agent(self, belt: Belt) -> BeltAgent:
        return BeltAgent(belt, self.boards[belt.id].port, self.password(belt.user),
                         self.inst.silence_s, self.inst.broker.root,
                         keep_latencies=self.keep_latencies)

    def start(self) -> SimFleet:
        self.broker.start()
        for b in self.inst.belts:
            self.boards[b.id] = VirtualBoard(flash=self.dir / f"belt{b.id}.flash",
                                             lockstep=self.lockstep,  # a stable port name:
                                             link=self.dir / f"belt{b.id}.tty").start()
        if self.with_agents:
            self.agent = Agent(self.url, [self.make_belt_agent(b) for b in self.inst.belts])
            self.agent.start()
            if not self.agent.wait_connected(10.0):
                raise RuntimeError("the agents did not connect to the broker within 10 s")
        return self

    def power_cut(self, belt: str) -> None:
        """Belt's board loses power (SIGKILL) and comes back on the same port and flash."""
        board = self.boards[belt]
        board.proc.kill()
        board.proc.wait()
        board.proc = None
        board.start()

    def client(self, user: str = "coordinator") -> FleetClient:
        return FleetClient(self.inst, user, self.password(user), self.url)

    def stop(self) -> None:
        if self.agent is not None:
            self.agent.stop()
        for b in self.boards.values():
            b.stop()
        self.broker.stop()
        if self._tmp is not None:
            self._tmp.cleanup()

    def __enter__(self) -> SimFleet:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
