"""Firmware over the air through the fleet: the agent forwards the OTA lines to its board (the
virtual board runs the firmware's own update path). A forged SHA-256 or a file that is no
firmware is refused and the board keeps its image; the link cut at many points or the agent
killed mid-update, then the board power-cut: it boots the image it ran, and the agent's status
reports it; a complete update then works."""

import hashlib
import os
import signal
import subprocess
import sys
from types import SimpleNamespace

from waiting import wait_for

from flyingbelt.fleet import agent
from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.installation import Belt
from flyingbelt.fleet.ota import make_image, ota_lines, parse_os
from flyingbelt.fleet.sim import SimFleet
from flyingbelt.params import REPO_ROOT

IMAGE = make_image("2.0.0", bytes(range(256)) * 9)  # 2624 bytes: 41 chunks


def fields(text: str) -> tuple:
    return tuple(text.split("*")[0].split(" "))


def image_of(fleet):
    return fleet.agent.belts[0].status_doc().get("image")


def board_image(c) -> tuple | None:
    """The board's own answer through the agent: (running version, how it booted, bytes of an
    update received), or None while the agent has no board (it reconnects)."""
    try:
        st = parse_os(c.command("1", "OS", leaf="ota", timeout_s=3))
    except TimeoutError:
        return None
    return (st["version"], st["boot"], st["received"]) if st else None


def test_update_through_the_agent(tmp_path, monkeypatch):
    with SimFleet(1, lockstep=True, directory=tmp_path) as fleet, fleet.client() as c:
        assert wait_for(lambda: image_of(fleet) is not None, 15)  # the agent opened its board
        factory = image_of(fleet)
        assert factory == fleet.agent.belts[0].board_status["fw"]  # the factory image runs
        forged = ota_lines(IMAGE, "6.6.6", sha256=hashlib.sha256(b"another").hexdigest())
        replies = [c.command("1", *fields(x), leaf="ota") for x in forged]
        assert all(r.startswith("OK") for r in replies[:-1])
        assert replies[-1].startswith("ERR 26 SHA OE")
        assert c.command("1", "OR", leaf="ota").startswith("ERR 27 OTA_STATE OR")
        assert image_of(fleet) == factory

        lines = ota_lines(IMAGE, "2.0.0")
        with fleet.client() as other:  # another requester: refused while c's update is open
            assert c.command("1", *fields(lines[0]), leaf="ota").startswith("OK OB")
            assert other.command("1", *fields(lines[0]), leaf="ota").startswith(
                "ERR 25 UPLOAD_OWNER OB")
            assert other.command("1", "OA", leaf="ota").startswith("ERR 25")
            assert other.command("1", "OS", leaf="ota").startswith("OK OS")  # reading is fine
            assert c.command("1", *fields(lines[1]), leaf="ota").startswith("OK OC 0 64")
            assert c.command("1", "OA", leaf="ota").startswith("OK OA")
            assert other.command("1", *fields(lines[0]), leaf="ota").startswith("OK OB")
        result = c.update_firmware("1", IMAGE, "2.0.0")  # `other` fell silent: its update is
        assert not result.ok and "ERR 25" in result.detail  # held for 10 s
        monkeypatch.setattr(agent, "UPLOAD_IDLE_S", 0.0)  # (as if 10 s had passed)
        result = c.update_firmware("1", IMAGE, "2.0.0")
        assert result.ok, result.detail
        assert wait_for(lambda: (c.status["1"].get("image"), c.status["1"].get("image_boot"))
                        == ("2.0.0", "valid"), 5)
        st = c.command("1", "STATUS")  # the restarted board got the agent's settings again
        assert f"idle_s={fleet.inst.silence_s:.3f}" in st.split()

        junk = c.update_firmware("1", b"\x00" * 300, "3.0.0")  # no firmware: refused at once
        assert not junk.ok and "ESP_ERR_OTA_VALIDATE_FAILED" in junk.detail
        silent = make_image("4.0.0", b"\x01" * 64, project="someone-else")
        bad = c.update_firmware("1", silent, "4.0.0", boot_s=2.0)  # boots, never answers
        assert not bad.ok and "did not answer" in bad.detail
        for _ in range(2):  # the owner power-cycles it (twice: once may catch the restart)
            fleet.power_cut("1")
        assert wait_for(lambda: board_image(c) == ("2.0.0", "rolled_back", "0"), 15)
        assert image_of(fleet) == "2.0.0"


def test_cut_at_many_points_then_power_cut(tmp_path):
    small = make_image("2.0.0", bytes(range(200)))  # 9 chunks
    lines = [*ota_lines(small, "2.0.0"), "OR"]
    with SimFleet(1, lockstep=True, directory=tmp_path) as fleet, fleet.client() as c:
        assert wait_for(lambda: image_of(fleet) is not None, 15)
        factory = image_of(fleet)
        for cut in (1, 5, len(lines) - 2, len(lines) - 1, len(lines)):
            for text in lines[:cut]:  # the coordinator's link goes after `cut` lines
                assert c.command("1", *fields(text), leaf="ota").startswith("OK")
            fleet.power_cut("1")
            boot = "valid"
            if cut == len(lines):  # after OR, before OV: the next power-on rolls back
                fleet.power_cut("1")
                boot = "rolled_back"
            assert wait_for(lambda: board_image(c) == (factory, boot, "0"), 15), cut  # noqa: B023
            assert image_of(fleet) == factory
        assert c.update_firmware("1", small, "2.0.0").ok
        assert image_of(fleet) == "2.0.0"


class Acks:
    def __init__(self):
        self.published = []

    def publish(self, topic, payload, qos=0, retain=False):
        self.published.append((topic, payload))


def test_the_ota_topic_takes_the_update_lines_only():
    # firmware/MQTT.md: ``ota`` carries OB|OC|OE|OA|OR|OV|OS; anything else published there
    # (a command of ``cmd``, the agent's own session, a target) is refused and acknowledged so
    a = agent.BeltAgent(Belt("7", 0.0, 0.0, 0.0), "loopback", "pw")
    a.client = acks = Acks()
    ota = ("OB", "OC", "OE", "OA", "OR", "OV", "OS")
    others = (*tp.MQTT_COMMANDS, "HELLO", "T", "US")
    for k, name in enumerate((*ota, *others)):
        a._on_message(None, None, SimpleNamespace(topic=a.topic("ota"),
                                                  payload=tp.encode_command(f"r:{k}", name)))
    assert [name for _, name, _ in a._commands] == list(ota)
    assert [code for _, code, _ in a.refusals] == [tp.E_NOT_ALLOWED] * len(others)
    refused = [p.decode().split(" ")[:3] for t, p in acks.published if t == a.topic("ack")]
    assert refused == [[f"r:{k}", "ERR", str(tp.E_NOT_ALLOWED)]
                       for k in range(len(ota), len(ota) + len(others))]


def start_agent(fleet, belt):
    env = {**os.environ, "FLYINGBELT_SECRETS": str(fleet.dir / "secrets.toml"),
           "PYTHONPATH": str(REPO_ROOT)}
    return subprocess.Popen(
        [sys.executable, "-c", "from flyingbelt.cli import main; main()", "agent",
         "--belt", belt, "--port", fleet.boards[belt].port, "--broker", fleet.url],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def test_agent_killed_mid_update(tmp_path):
    with SimFleet(1, lockstep=True, directory=tmp_path, agents=False) as fleet, \
            fleet.client() as c:
        agent = start_agent(fleet, "1")
        try:
            assert wait_for(lambda: "image" in c.status.get("1", {}), 20)
            factory = c.status["1"]["image"]
            for text in ota_lines(IMAGE, "2.0.0")[:15]:
                assert c.command("1", *fields(text), leaf="ota", timeout_s=10).startswith("OK")
            agent.send_signal(signal.SIGKILL)
            agent.wait()
            assert wait_for(lambda: c.status["1"].get("online") is False, 10)
            agent = start_agent(fleet, "1")  # a new agent: a new session, the half image void
            assert wait_for(lambda: "image" in c.status["1"], 20)  # online, its board opened
            assert c.status["1"]["image"] == factory
            assert c.command("1", *fields(ota_lines(IMAGE, "2.0.0")[15]),
                             leaf="ota").startswith("ERR 27 OTA_STATE OC no OB")
            fleet.power_cut("1")
            assert wait_for(lambda: board_image(c) == (factory, "valid", "0"), 15)
            result = c.update_firmware("1", IMAGE, "2.0.0", timeout_s=10)
            assert result.ok, result.detail
            assert wait_for(lambda: c.status["1"].get("image") == "2.0.0", 5)
        finally:
            agent.kill()
            agent.wait()
