"""An agent killed (SIGKILL): the broker's last will shows its belt offline, its board returns
to the idle angle by itself after the silence timeout; the other belt carries on."""

import math
import os
import signal
import subprocess
import sys
import time

from waiting import wait_for

from flyingbelt.device import BeltClient
from flyingbelt.fleet.coordinator import TargetStreamer
from flyingbelt.fleet.sim import SimFleet
from flyingbelt.params import REPO_ROOT


def start_agent(fleet, belt):
    env = {**os.environ, "FLYINGBELT_SECRETS": str(fleet.dir / "secrets.toml"),
           "PYTHONPATH": str(REPO_ROOT)}
    return subprocess.Popen(
        [sys.executable, "-c", "from flyingbelt.cli import main; main()", "agent",
         "--belt", belt, "--port", fleet.boards[belt].port, "--broker", fleet.url,
         "--silence", "1.0"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def test_killed_agent_goes_offline_and_its_belt_idles(tmp_path):
    with SimFleet(2, directory=tmp_path, silence_s=1.0, agents=False) as fleet:
        procs = {b: start_agent(fleet, b) for b in ("1", "2")}
        try:
            coord = fleet.client().connect()
            assert wait_for(lambda: all(coord.status.get(b, {}).get("online")
                                        for b in procs), 15)
            homed = coord.home(list(procs), timeout_s=40)
            assert all(r.ok for r in homed), homed
            streamer = TargetStreamer(coord.client, list(procs)).start()
            streamer.set("1", math.radians(60.0))
            streamer.set("2", math.radians(-50.0))
            assert wait_for(lambda: all(coord.status[b].get("state") == "RUN"
                                        for b in procs), 30)

            # belt 1 on its way (its agent's status: the board's STATUS, once a second)
            assert wait_for(lambda: coord.status["1"].get("pos", 0) > 100, 30)
            procs["1"].send_signal(signal.SIGKILL)
            procs["1"].wait()
            t_kill = time.monotonic()
            assert wait_for(lambda: coord.status["1"].get("online") is False, 30)
            offline_after_s = time.monotonic() - t_kill
            assert coord.status["1"].get("reason") == "agent lost"  # the broker's last will
            assert offline_after_s < 5.0  # the socket closes at once; keep-alive 2 s × 1.5 at most

            # the board, on its own: no target for 1 s → the idle angle (0°) through its shaper
            with BeltClient(fleet.boards["1"].port) as board:
                assert wait_for(lambda: board.status()["state"] == "IDLE", 30, 0.2)
                assert int(board.status()["target"]) == 0
                # and gets there (the shaper may first finish the move it was in: seconds)
                assert wait_for(lambda: int(board.status()["pos"]) == 0, 30, 0.2)
            # belt 2 was not disturbed
            assert coord.status["2"]["online"] is True
            assert coord.status["2"]["state"] == "RUN"
            streamer.stop()
            coord.close()
        finally:
            for p in procs.values():
                if p.poll() is None:
                    p.terminate()
                    p.wait(5)
