"""Nobody else in: every attack on the fleet is refused and logged, and none reaches a board's
motion (the boards' own STATUS counters are the truth), while the legitimate path still works."""

import logging
import time

import numpy as np
import pytest
from waiting import wait_for

from flyingbelt.device.protocol import checksum
from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.mqtt import connect, make_client
from flyingbelt.fleet.sim import SimFleet, grid_installation
from flyingbelt.shaping import default_shaper


def board_state(c, belt):
    line = c.command(belt, "STATUS")
    kv = dict(f.split("=", 1) for f in line.split("*")[0].split()[2:] if "=" in f)
    return {k: kv[k] for k in ("state", "pos", "target", "frames", "seq", "crc", "taps",
                               "idle_deg", "idle_s")}


def publish(client, topic, payload, qos=1):
    client.publish(topic, payload, qos).wait_for_publish(2)


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    d = tmp_path_factory.mktemp("fleet-security")
    inst = grid_installation(4, d, 0)
    inst = type(inst)(inst.belts[2:], (), inst.broker, 2.0)  # belts "3" and "4"
    with SimFleet(inst=inst, lockstep=True, directory=d) as f:
        with f.client() as c:  # each agent has its board open (it says so in its status)
            assert wait_for(lambda: all(c.status.get(b, {}).get("board") for b in ("3", "4")),
                            30)
            homed = c.home(["3", "4"])
            assert all(r.ok for r in homed), homed
        yield f


def test_attacks_are_refused_logged_and_never_reach_motion(fleet, caplog):
    caplog.set_level(logging.WARNING, logger="flyingbelt.agent")
    url, log = fleet.url, fleet.files.log
    coord = fleet.client().connect()
    before = {b: board_state(coord, b) for b in ("3", "4")}
    refused_by_broker_connect = 0
    for user, password in ((None, None), ("belt-3", "not-the-password")):
        c = make_client(url, user or "", password or "")
        if user is None:
            c.username_pw_set(None, None)  # anonymous
        with pytest.raises(ConnectionError, match="refused"):
            connect(c, timeout_s=3)
        refused_by_broker_connect += 1

    # belt 3's agent credentials, and the read-only viewer, publishing commands and targets
    denied = 0
    now = int(time.time() * 1e6)
    for user, belt in (("belt-3", "4"), ("viewer", "3"), ("viewer", "4")):
        c = make_client(url, user, fleet.password(user))
        connect(c)
        publish(c, tp.topic(belt, "cmd"), tp.encode_command("x:1", "STOP"))
        publish(c, tp.topic(belt, "cmd"), tp.encode_command("x:2", "IDLE", "45.0", "1.0"))
        publish(c, tp.topic(belt, "target"), tp.encode_target(now, 900, 90.0), qos=0)
        denied += 3
        c.disconnect()
        c.loop_stop()

    # the coordinator's own credentials with bad payloads: the agent refuses each
    forged = default_shaper()
    wrong_sum = f"IDLE 45 1*{checksum('IDLE 45 1') ^ 0x5A:02X}".encode()
    bad_cmds = [
        (b"\xff\xfe HOME", tp.E_PAYLOAD),                               # not ASCII
        (b"r:1 STOP", tp.E_PAYLOAD),                                    # no checksum
        (b"r:2 " + wrong_sum, tp.E_PAYLOAD),                            # wrong checksum
        (b"r:3 " + tp.line("HELLO", 1).encode(), tp.E_NOT_ALLOWED),     # the agent's session
        (b"r:4 " + tp.line("T", 5, "10.0").encode(), tp.E_NOT_ALLOWED), # targets: not on cmd
        (b"r:5 " + tp.line("STOP", "x" * 220).encode(), tp.E_TOO_BIG),  # line over 200 bytes
        (b"r:6 " + b"S" * 300, tp.E_TOO_BIG),                           # payload over 256
        (b"bad id! " + tp.line("STOP").encode(), tp.E_PAYLOAD),         # malformed request id
        (b"r:7 " + tp.line("STOP", "now\x07").encode(), tp.E_PAYLOAD),  # a control byte
    ]
    for p, _ in bad_cmds:
        publish(coord.client, tp.topic("3", "cmd"), p)
    bad_targets = [
        b"123 T 1 45.0",                                   # no checksum
        b"notatime " + tp.line("T", 1, "45.0").encode(),
        str(now).encode() + b" " + tp.line("T", 1, "nan").encode(),
        str(now).encode() + b" " + tp.line("T", 1, "1e9").encode(),
        str(now).encode() + b" " + tp.line("HOME").encode(),
        b"9" * 300,
    ]
    for p in bad_targets:
        publish(coord.client, tp.topic("4", "target"), p, qos=0)
    # a forged shaper: right taps, wrong CRC; the board refuses it at UE
    lines = [ln.decode().rstrip("\n").split("*")[0].split(" ")
             for ln in tp_upload_lines(forged)]
    lines[0][2] = f"{(int(lines[0][2], 16) ^ 0x1):08x}"
    replies = [coord.command("3", *f) for f in lines]
    assert replies[-1].startswith("ERR 7 CRC UE"), replies[-1]

    # a packet over the broker's limit: the broker drops that client
    big = make_client(url, "coordinator", fleet.password("coordinator"))
    connect(big)
    big.publish(tp.topic("3", "cmd"), b"r:9 " + b"A" * 4000, 1)
    assert wait_for(lambda: "disconnected due to oversize packet" in log.read_text(), 30)
    big.loop_stop()

    # everything in flight has arrived once each agent has refused all it was sent (the
    # payloads were published in order on one connection, before the STATUS below)
    agents = {a.belt.id: a for a in fleet.agent.belts}
    assert wait_for(lambda: agents["3"].count.refused >= len(bad_cmds)
                    and agents["4"].count.refused >= len(bad_targets), 30)
    assert wait_for(lambda: log.read_text().count("Denied PUBLISH") >= denied, 30)
    after = {b: board_state(coord, b) for b in ("3", "4")}
    assert after == before, "an attack reached a board"

    assert agents["3"].count.refused == len(bad_cmds)
    assert agents["4"].count.refused == len(bad_targets)
    assert agents["3"].count.forwarded == agents["4"].count.forwarded == 0
    logged = [r for r in caplog.records if "refused" in r.getMessage()]
    assert len(logged) == len(bad_cmds) + len(bad_targets)
    assert [c for _, c, _ in agents["3"].refusals] == [c for _, c in bad_cmds]
    text = log.read_text()
    assert text.count("Denied PUBLISH") == denied
    assert text.count("not authorised") >= refused_by_broker_connect  # paho may retry once
    assert "disconnected due to oversize packet" in text

    # the legitimate path works: one good target moves belt 4's frame counter by exactly one
    publish(coord.client, tp.topic("4", "target"),
            tp.encode_target(int(time.time() * 1e6), 1, 30.0), qos=0)
    assert wait_for(lambda: agents["4"].count.forwarded >= 1, 30)
    assert int(board_state(coord, "4")["frames"]) == int(before["4"]["frames"]) + 1
    assert agents["4"].count.forwarded == 1
    coord.close()


def tp_upload_lines(shaper):
    from flyingbelt.device.protocol import upload_lines

    return upload_lines(np.asarray(shaper.taps), shaper.ts_s)
