"""``fleet upload``/``status``/``stop``: per-belt verification by the board's own CRC, a summary
naming the belt that failed, one upload at a time per board."""

import json
from threading import Event

import numpy as np
from waiting import wait_for

from flyingbelt.cli import main
from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.mqtt import connect, make_client
from flyingbelt.fleet.sim import SimFleet
from flyingbelt.shaping.coeffs import crc32_of_taps, save_xml
from flyingbelt.shaping.shaper import Shaper


def installation_toml(fleet, path):
    lines = ["[broker]", 'host = "127.0.0.1"', f"port = {fleet.files.port}",
             f'secrets = "{fleet.dir / "secrets.toml"}"', "[fleet]", "silence_s = 2.0"]
    for b in fleet.inst.belts:
        lines += ["[[belt]]", f'id = "{b.id}"', f"x_m = {b.x_m}", f"y_m = {b.y_m}"]
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_upload_verifies_each_belt_and_names_the_failure(tmp_path, capsys):
    taps = np.hanning(90)[1:-1]
    shaper = Shaper(taps / taps.sum(), 0.01, kind="file")
    xml = tmp_path / "shaper.xml"
    save_xml(shaper, xml)
    with SimFleet(3, lockstep=True, directory=tmp_path / "fleet") as fleet:
        inst_file = installation_toml(fleet, tmp_path / "installation.toml")
        fleet.boards["3"].stop()  # belt 3's board is unplugged
        rc = main(["fleet", "upload", str(xml), "--belts", "all", "--installation", inst_file])
        out = capsys.readouterr().out
        assert rc == 1
        assert "2/3 belts succeeded; failed: 3" in out
        crc = crc32_of_taps(Shaper(taps / taps.sum(), 0.01).taps)
        with fleet.client() as c:
            for b in ("1", "2"):  # the board's own STATUS, not the tool's word
                st = c.command(b, "STATUS")
                assert f"crc={crc:08x}" in st and f"taps={shaper.n}" in st

        status: dict = {}

        def fleet_status() -> bool:  # every belt's retained status read, and belt 3's latest
            main(["fleet", "status", "--installation", inst_file, "--json"])
            status.clear()
            status.update(json.loads(capsys.readouterr().out))
            return all(b in status for b in ("1", "2", "3")) and \
                status["3"].get("board") is False

        # the agent publishes its status every period: wait for the one after the failure
        assert wait_for(fleet_status, 30.0, 0.2)
        assert status["1"]["crc"] == f"{crc:08x}" and status["1"]["taps"] == shaper.n
        assert status["3"]["online"] is True and status["3"]["board"] is False
        table = []

        def fleet_table() -> bool:  # the same as a table, once all three are read
            main(["fleet", "status", "--installation", inst_file])
            table[:] = [capsys.readouterr().out]
            return "OFFLINE" not in table[0]

        assert wait_for(fleet_table, 30.0, 0.2)
        assert "no board" in table[0] and "2/3 belts online" in table[0]


def test_a_second_uploader_is_refused_while_an_upload_is_open(tmp_path):
    shaper = Shaper(np.full(40, 1 / 40), 0.01, kind="file")
    fleet = SimFleet(1, lockstep=True, directory=tmp_path)
    with fleet, fleet.client() as a, fleet.client() as b:
        before = a.command("1", "STATUS")
        assert a.command("1", "UB", shaper.n, f"{crc32_of_taps(shaper.taps):08x}",
                         10000).startswith("OK UB")
        reply = b.command("1", "UB", 16, "00000000", 10000)
        assert reply.startswith("ERR 25 UPLOAD_OWNER")
        result = b.upload(shaper, "1")
        assert not result.ok and "UPLOAD_OWNER" in result.detail
        assert a.upload(shaper, "1").ok  # the owner may start again and finish
        after = a.command("1", "STATUS")
        assert before != after and f"taps={shaper.n}" in after
        wrong_ts = Shaper(np.full(40, 1 / 40), 0.005, kind="file")
        refused = a.upload(wrong_ts, "1")
        assert not refused.ok and "--ts 0.01" in refused.detail
        assert a.command("1", "STATUS") == after  # nothing was sent
        stop = a.broadcast(["1"], "STOP")
        assert stop[0].ok and "STOPPED" in a.command("1", "STATUS")


def test_an_upload_to_an_offline_or_never_seen_belt_sends_nothing(tmp_path):
    shaper = Shaper(np.full(40, 1 / 40), 0.01, kind="file")
    with SimFleet(2, directory=tmp_path, agents=False) as fleet:
        gone = make_client(fleet.url, "belt-1", fleet.password("belt-1"))
        connect(gone)  # belt 1's agent left its last word: offline
        gone.publish(tp.topic("1", "status"), json.dumps(
            {"online": False, "belt": "1", "reason": "agent lost"}), 1,
            retain=True).wait_for_publish(10)
        gone.disconnect()
        gone.loop_stop()
        with fleet.client() as c:
            assert c.wait_status(["1"], 30.0)["1"]["online"] is False
            sent = []
            c.send = lambda belt, fields, leaf="cmd": sent.append(fields) or ("r", Event())
            result = c.upload(shaper, "1", timeout_s=0.5)
            assert not result.ok and result.detail == "offline (agent lost)"
            result = c.upload(shaper, "2", timeout_s=0.5)  # belt 2 never had an agent
            assert not result.ok and "never seen" in result.detail
            assert sent == []
