"""The package against the virtual board through a real pty with pyserial: upload, commit,
restart on the same flash, faults, bad frames, reconnection and a 10-minute stream."""

import json
import os
import random
import zlib

import numpy as np
import pytest
import serial

from flyingbelt.cli import main
from flyingbelt.device import BeltClient, DeviceError
from flyingbelt.device.protocol import decode, encode, upload_lines
from flyingbelt.device.strategies import default_strategy
from flyingbelt.device.vectors import VECTORS, text
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.shaping import design, paper_modes
from flyingbelt.shaping.coeffs import crc32_of_taps, save_xml


@pytest.fixture(scope="module")
def shaper():
    return design(paper_modes(), 0.01, 0.3)


@pytest.fixture
def board(tmp_path):
    with VirtualBoard(flash=tmp_path / "flash.bin", lockstep=True) as vb:
        yield vb


def raw(port):
    return serial.Serial(port, 115200, timeout=2)


def send(ser, line: bytes):
    ser.write(line)
    return decode(ser.readline())


def test_shared_vectors_are_the_python_stream():
    # the committed file is what ShaperStream produces now (ctest checks the C++ side)
    assert VECTORS.read_text() == text()


def test_upload_commit_restart_keeps_the_crc(tmp_path, shaper):
    flash = tmp_path / "flash.bin"
    with VirtualBoard(flash=flash, lockstep=True) as vb, BeltClient(vb.port) as belt:
        default = np.concatenate([s.taps for s in default_strategy().shapers])
        assert int(belt.status()["crc"], 16) == crc32_of_taps(default)  # the built-in one
        crc = belt.upload(shaper)
    with VirtualBoard(flash=flash, lockstep=True) as vb, BeltClient(vb.port) as belt:
        st = belt.status()
        assert int(st["crc"], 16) == crc and int(st["taps"]) == shaper.n


@pytest.mark.parametrize("cut", [1, 7, 20])
def test_cut_upload_and_restart_before_commit_keep_the_old_set(tmp_path, shaper, cut):
    flash = tmp_path / "flash.bin"
    lines = upload_lines(shaper.taps, shaper.ts_s)
    with VirtualBoard(flash=flash, lockstep=True) as vb:
        with BeltClient(vb.port) as belt:
            before = belt.status()["crc"]
        with raw(vb.port) as ser:
            for line in lines[:cut]:
                assert send(ser, line).ok
        vb.restart()  # the board restarts before UE
        with BeltClient(vb.port) as belt:
            assert belt.status()["crc"] == before


def test_corrupt_chunk_and_wrong_crc_are_refused_with_the_reason(board, shaper):
    lines = upload_lines(shaper.taps, shaper.ts_s)
    with BeltClient(board.port) as belt:
        before = belt.status()["crc"]
    with raw(board.port) as ser:
        # a corrupt chunk: one tap's bits changed, checksum recomputed (a bad write upstream)
        body = lines[3].decode().split("*")[0]
        parts = body.split(" ")
        parts[2] = "3f800000" + parts[2][8:]
        assert send(ser, lines[0]).ok and send(ser, lines[1]).ok and send(ser, lines[2]).ok
        assert send(ser, encode(*parts)).ok
        for line in lines[4:-1]:
            assert send(ser, line).ok
        r = send(ser, lines[-1])
        assert not r.ok and r.code == 7 and "CRC" in r.text
        # a flipped character without a new checksum: refused at the line level
        bad = bytearray(lines[2])
        bad[6] ^= 1
        r = send(ser, bytes(bad))
        assert not r.ok and r.code == 1
        # a commit without an upload
        r = send(ser, encode("UE"))
        assert not r.ok and r.code == 6
    with BeltClient(board.port) as belt:
        assert belt.status()["crc"] == before


def test_bad_frames_are_errors_and_the_link_recovers(board):
    with BeltClient(board.port) as belt:
        belt.home()
        belt.target(30.0)
        held = belt.status()["target"]
    with raw(board.port) as ser:
        for line in (encode("T", 2, "nan"), encode("T", 3, "inf"), encode("T", 4, "-1e12"),
                     b"T 5 10\n", b"X" * 400 + b"\n"):
            r = send(ser, line)
            assert not r.ok, line
        rng = random.Random(3)
        for _ in range(200):
            junk = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 120)))
            ser.write(junk.replace(b"\n", b"") + b"\n")
            assert not decode(ser.readline()).ok
    with BeltClient(board.port) as belt:
        st = belt.status()
        assert st["target"] == held  # the motor holds its last valid target
        belt.seq = 5
        belt.target(40.0)  # and the link works without a restart
        assert belt.status()["state"] == "RUN"


def test_client_reports_refusals(board):
    with BeltClient(board.port) as belt, pytest.raises(DeviceError, match="ERR 10"):
        belt.target(10.0)  # not homed yet


def test_reconnects_when_the_port_comes_back(tmp_path):
    link = tmp_path / "belt-port"
    vb = VirtualBoard(flash=tmp_path / "f.bin", lockstep=True, link=link).start()
    try:
        belt = BeltClient(str(link), reconnect_s=10).open()
        belt.status()
        vb.restart()  # a new pty behind the same name
        assert belt.status()["state"] == "STOPPED"
        assert belt.reconnects == 1
        belt.close()
    finally:
        vb.stop()


def test_ten_simulated_minutes_lose_or_reorder_no_frame(board):
    with BeltClient(board.port) as belt:
        belt.home()
        rng = np.random.default_rng(0)
        angles = np.cumsum(rng.normal(0, 0.5, 60_000))  # 10 min at 100 Hz
        assert belt.stream(angles, paced=False) == 60_000
        st = belt.status()
    assert (int(st["frames"]), int(st["gaps"]), int(st["seq"])) == (60_000, 0, 60_000)


def test_cli_upload_and_status(tmp_path, capsys, shaper, monkeypatch):
    xml = save_xml(shaper, tmp_path / "s.xml")
    with VirtualBoard(flash=tmp_path / "f.bin", lockstep=True) as vb:
        monkeypatch.setenv("FLYINGBELT_PORT", vb.port)
        assert main(["upload", str(xml)]) == 0
        capsys.readouterr()
        assert main(["status", "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
    assert doc["shaper_crc32"] == f"{crc32_of_taps(shaper.taps):08x}"
    # independent of the package's CRC helper: zlib over the file's own taps as float32 LE
    taps_text = xml.read_text().split("<taps", 1)[1].split(">", 1)[1].split("<", 1)[0]
    file_crc = zlib.crc32(np.array(taps_text.split(), dtype="<f4").tobytes())
    assert int(doc["shaper_crc32"], 16) == file_crc
    assert (doc["shaper_taps"], doc["ts_us"], doc["state"]) == (shaper.n, 10000, "STOPPED")


def test_cli_without_a_port_says_so(capsys, monkeypatch):
    monkeypatch.delenv("FLYINGBELT_PORT", raising=False)
    assert main(["status"]) == 2
    assert "FLYINGBELT_PORT" in capsys.readouterr().err


def test_cli_refuses_a_bad_xml_before_sending(tmp_path, capsys):
    f = tmp_path / "bad.xml"
    f.write_text("<flyingbelt-shaper version='1'/>")
    assert main(["upload", str(f), "--port", os.devnull]) == 2
    assert "missing <sampling>" in capsys.readouterr().err
