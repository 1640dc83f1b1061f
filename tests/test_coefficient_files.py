"""Coefficient files: round trip, validation of tampered or broken files, atomic writes, the
C header of a shaper."""


import numpy as np
import pytest

from flyingbelt import io as fio
from flyingbelt.shaping import design, paper_modes
from flyingbelt.shaping.coeffs import (
    CoefficientFileError,
    crc32_of_taps,
    from_xml,
    load_xml,
    save_xml,
    to_c_header,
    to_xml,
)


@pytest.fixture(scope="module")
def shaper():
    return design(paper_modes(), 0.01, 0.15)


def test_round_trip_is_exact_in_float32(shaper, tmp_path):
    f = save_xml(shaper, tmp_path / "s.xml")
    back = load_xml(f)
    np.testing.assert_array_equal(back.taps.astype(np.float32), shaper.taps.astype(np.float32))
    assert (back.ts_s, back.n_min, back.s_f, back.kind) == (0.01, shaper.n_min, 0.15, "h2")
    assert back.modes.omega == shaper.modes.omega
    assert back.meta["crc32"] == crc32_of_taps(shaper.taps)


def _edit(text, old, new):
    assert old in text
    return text.replace(old, new, 2 if old == "flyingbelt-shaper" else 1)


def test_tampered_tap_fails_the_crc(shaper):
    # swap two taps: every value is valid and the sum is unchanged, only the CRC can tell
    text = to_xml(shaper)
    a, b = text.split('">')[-1].split()[:2]
    bad = _edit(text, f"{a} {b} ", f"{b} {a} ")
    with pytest.raises(CoefficientFileError, match="CRC-32 mismatch"):
        from_xml(bad)


@pytest.mark.parametrize(("old", "new", "match"), [
    ('version="1"', 'version="7"', "schema version 7"),
    ('ts_s="0.01"', 'ts_s="-0.01"', "ts_s must be > 0"),
    ('ts_s="0.01"', 'ts_s="nan"', "ts_s must be finite"),
    ('n="474"', 'n="475"', "n = 475 but 474 taps"),
    ("flyingbelt-shaper", "other", "root element"),
    ("<sampling", "<smpling", "missing <sampling>"),
    ('crc32="', 'crc="', "no attribute 'crc32'"),
])
def test_broken_files_name_the_problem(shaper, old, new, match):
    with pytest.raises(CoefficientFileError, match=match):
        from_xml(_edit(to_xml(shaper), old, new))


def test_values_are_validated_before_the_crc():
    from flyingbelt.shaping.shaper import Shaper

    def file_with(taps):
        text = to_xml(Shaper(np.array([0.5, 0.5]), 0.01, kind="x"))
        return text.replace("0.5 0.5", " ".join(taps))

    with pytest.raises(CoefficientFileError, match="finite"):
        from_xml(file_with(["nan", "0.5"]))
    with pytest.raises(CoefficientFileError, match=">= 0"):
        from_xml(file_with(["1.5", "-0.5"]))
    with pytest.raises(CoefficientFileError, match=r"sum to 0\.9"):
        from_xml(file_with(["0.4", "0.5"]))
    with pytest.raises(CoefficientFileError, match="non-number"):
        from_xml(file_with(["abc", "0.5"]))


def test_firmware_length_limit(shaper):
    with pytest.raises(CoefficientFileError, match="exceeds the firmware's limit of 400"):
        from_xml(to_xml(shaper), max_taps=400)


def test_entity_expansion_is_refused():
    bomb = ('<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaaaaaaaa">'
            '<!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;">]><flyingbelt-shaper version="1">&b;'
            "</flyingbelt-shaper>")
    with pytest.raises(CoefficientFileError, match="refused"):
        from_xml(bomb)
    with pytest.raises(CoefficientFileError, match="not well-formed"):
        from_xml("<flyingbelt-shaper version='1'><taps>")


def test_unreadable_file(tmp_path):
    with pytest.raises(CoefficientFileError, match="cannot read"):
        load_xml(tmp_path / "missing.xml")
    (tmp_path / "bin.xml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(CoefficientFileError, match="cannot read"):
        load_xml(tmp_path / "bin.xml")


def test_failed_write_keeps_the_old_file(shaper, tmp_path, monkeypatch):
    f = save_xml(shaper, tmp_path / "s.xml")
    before = f.read_bytes()

    def boom(fd):
        raise OSError("disk full")

    monkeypatch.setattr(fio.os, "fsync", boom)
    with pytest.raises(OSError, match="disk full"):
        save_xml(design(paper_modes(), 0.01, 0.5), f)
    assert f.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.xml"]  # no temporary left


def test_header_lists_every_tap(shaper):
    text = to_c_header(shaper)
    body = text.split("{", 1)[1].split("}", 1)[0]
    values = np.array([float(v.rstrip("f")) for v in body.replace(",", " ").split()])
    np.testing.assert_array_equal(values.astype(np.float32), shaper.taps.astype(np.float32))
    assert f"0x{crc32_of_taps(shaper.taps):08x}u" in text
