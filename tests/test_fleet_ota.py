"""Firmware over the air (the simulated board-side store): an interrupted or corrupted update
never leaves the board unbootable, a wrong SHA-256 is refused before anything is bootable, a
trial boot that is not validated rolls back; and the same lines through an agent."""

import hashlib

import pytest

from flyingbelt.fleet import topics as tp
from flyingbelt.fleet.ota import SimulatedOtaStore, make_image, ota_lines
from flyingbelt.fleet.sim import SimFleet

IMAGE = make_image("2.0.0", bytes(range(256)) * 9)  # 2324 bytes: 37 chunks


def send(store, lines):
    return [store.handle(x) for x in lines]


def test_update_trial_validate(tmp_path):
    s = SimulatedOtaStore(tmp_path)
    assert s.running.version == "factory"
    replies = send(s, ota_lines(IMAGE, "2.0.0"))
    assert all(r.startswith("OK") for r in replies), replies
    assert s.handle(tp.line("OR")).startswith("OK OR 1 2.0.0 trial")
    assert s.handle(tp.line("OV")).startswith("OK OV 1")
    assert s.boot().version == "2.0.0"  # validated: survives a reboot


def test_unvalidated_trial_rolls_back(tmp_path):
    s = SimulatedOtaStore(tmp_path)
    send(s, ota_lines(IMAGE, "2.0.0"))
    s.handle(tp.line("OR"))
    assert s.running.version == "2.0.0"
    b = SimulatedOtaStore(tmp_path).running  # power cycle before OV: a new process, same flash
    assert b.version == "factory" and b.rolled_back


def test_wrong_sha_is_refused_and_nothing_is_bootable(tmp_path):
    s = SimulatedOtaStore(tmp_path)
    forged = ota_lines(IMAGE, "6.6.6", sha256=hashlib.sha256(b"another image").hexdigest())
    replies = send(s, forged)
    assert replies[-1].startswith("ERR 26 SHA OE")
    assert s.handle(tp.line("OR")).startswith("ERR 27 OTA_STATE OR")
    assert SimulatedOtaStore(tmp_path).running.version == "factory"


def test_image_that_does_not_start_rolls_back_at_once(tmp_path):
    s = SimulatedOtaStore(tmp_path)
    bad = b"\xde\xad" * 100  # its SHA-256 is right, but it is no firmware
    send(s, ota_lines(bad, "9.9.9"))
    assert "rolled_back" in s.handle(tp.line("OR"))
    assert s.running.version == "factory"


@pytest.mark.parametrize("cut", [0, 1, 2, 17, 37, 38, 39, 40])
def test_cut_anywhere_leaves_a_bootable_board(tmp_path, cut):
    """The link cut after `cut` lines (0: nothing sent; 39: after OE; 40: after OR, before OV),
    then the board power-cycled, twice."""
    s = SimulatedOtaStore(tmp_path)
    lines = [*ota_lines(IMAGE, "2.0.0"), tp.line("OR")]
    send(s, lines[:cut])
    for _ in range(2):
        b = SimulatedOtaStore(tmp_path).running
        assert b.version in ("factory", "2.0.0")
    assert b.version == "factory"  # nothing was validated
    # and a complete update still works afterwards
    s = SimulatedOtaStore(tmp_path)
    assert all(r.startswith("OK") for r in send(s, ota_lines(IMAGE, "2.0.0")))


def test_killed_mid_chunk_write(tmp_path):
    """A process killed while writing a chunk: the slot file ends in half a chunk."""
    s = SimulatedOtaStore(tmp_path)
    send(s, ota_lines(IMAGE, "2.0.0")[:10])
    with open(tmp_path / f"slot{s.inactive}.bin", "ab") as f:
        f.write(b"\x00" * 13)
    assert SimulatedOtaStore(tmp_path).running.version == "factory"


def test_ota_through_the_agent(tmp_path):
    with SimFleet(1, lockstep=True, directory=tmp_path, ota=True) as fleet, \
            fleet.client() as c:
        forged = ota_lines(IMAGE, "6.6.6", sha256="0" * 64)
        replies = [c.command("1", *x.split("*")[0].split(" "), leaf="ota") for x in forged]
        assert replies[-1].startswith("ERR 26 SHA")
        assert fleet.agent.belts[0].status_doc()["image"] == "factory"
        result = c.update_firmware("1", IMAGE, "2.0.0")
        assert result.ok, result.detail
        assert fleet.agent.belts[0].status_doc()["image"] == "2.0.0"
        bad = c.update_firmware("1", b"\x00" * 300, "3.0.0")  # no firmware: rolled back
        assert not bad.ok and "did not start" in bad.detail
        assert fleet.agent.belts[0].status_doc()["image"] == "2.0.0"
