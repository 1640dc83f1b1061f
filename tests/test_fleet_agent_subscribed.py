"""An agent counts as connected only once the broker holds its subscriptions: a command sent
the moment ``wait_connected`` returns is acknowledged even when the agent's SUBSCRIBE reaches
the broker late (a loaded computer, a slow link), instead of finding no subscriber and being
dropped by the broker."""

import socket
import threading
import time

from flyingbelt.fleet.agent import Agent
from flyingbelt.fleet.sim import SimFleet

SUBSCRIBE_DELAY_S = 2.0


class SlowSubscribeProxy:
    """TCP between one agent and the broker; the agent's second write (its SUBSCRIBE, sent
    after the CONNACK) is held back ``SUBSCRIBE_DELAY_S``, everything else passes at once."""

    def __init__(self, broker_port: int) -> None:
        self.broker_port = broker_port
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        self.held = threading.Event()
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        while True:
            try:
                down, _ = self.listener.accept()
            except OSError:
                return
            up = socket.create_connection(("127.0.0.1", self.broker_port))
            threading.Thread(target=self._pump, args=(down, up, True), daemon=True).start()
            threading.Thread(target=self._pump, args=(up, down, False), daemon=True).start()

    def _pump(self, src: socket.socket, dst: socket.socket, from_agent: bool) -> None:
        writes = 0
        try:
            while data := src.recv(65536):
                writes += 1
                if from_agent and writes == 2 and not self.held.is_set():
                    self.held.set()
                    time.sleep(SUBSCRIBE_DELAY_S)
                dst.sendall(data)
        except OSError:
            pass
        finally:
            for s in (src, dst):
                s.close()

    def close(self) -> None:
        self.listener.close()


def test_a_command_right_after_connecting_is_acknowledged(tmp_path):
    with SimFleet(1, lockstep=True, directory=tmp_path, agents=False) as fleet, \
            fleet.client() as coord:
        proxy = SlowSubscribeProxy(fleet.files.port)
        belt_agent = fleet.make_belt_agent(fleet.inst.belts[0])
        agent = Agent(f"mqtt://127.0.0.1:{proxy.port}", [belt_agent])
        try:
            agent.start()
            assert proxy.held.wait(30.0)  # the SUBSCRIBE is held back: the case under test
            t_held = time.monotonic()
            early = belt_agent.connected.is_set()
            assert not early or time.monotonic() - t_held > SUBSCRIBE_DELAY_S
            assert agent.wait_connected(30.0)
            reply = coord.command(belt_agent.belt.id, "STATUS", timeout_s=30.0)
            assert reply.startswith("OK STATUS")
        finally:
            agent.stop()
            proxy.close()
