"""What goes to the board is checked on the host first, and bad input is named: coefficient and
modes files (order, n, size), the stream's angles, a shaper for another sample time."""

import tracemalloc

import numpy as np
import pytest

from flyingbelt.cli import main
from flyingbelt.device import BeltClient, DeviceError, board_compatibility
from flyingbelt.device.compat import warn_board_compatibility
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.modes import ModalSet
from flyingbelt.shaping import default_shaper
from flyingbelt.shaping.coeffs import CoefficientFileError, load_xml, save_xml
from flyingbelt.shaping.shaper import Shaper


@pytest.fixture(scope="module")
def good_xml(tmp_path_factory):
    return save_xml(default_shaper(), tmp_path_factory.mktemp("x") / "good.xml").read_text()


def edited(tmp_path, text, old, new):
    assert old in text
    p = tmp_path / "edited.xml"
    p.write_text(text.replace(old, new, 1))
    return p


@pytest.mark.parametrize("order", ["x", "1.9", "3", "-1", ""])
def test_a_bad_mode_order_in_a_coefficient_file_names_the_file_and_the_field(
        tmp_path, good_xml, order):
    p = edited(tmp_path, good_xml, 'order="1"', f'order="{order}"')
    with pytest.raises(CoefficientFileError, match="order") as e:
        load_xml(p)
    assert str(p) in str(e.value)


@pytest.mark.parametrize("n", ["1.9", "474.0", "x", "-474", "4.74e2"])
def test_n_must_be_a_whole_number(tmp_path, good_xml, n):
    p = edited(tmp_path, good_xml, 'n="474"', f'n="{n}"')
    with pytest.raises(CoefficientFileError, match=f"{p}.*n = '{n}' is not a whole number"):
        load_xml(p)


def test_n_beyond_the_limit_is_refused_before_the_taps_are_parsed(tmp_path, good_xml):
    p = edited(tmp_path, good_xml, 'n="474"', 'n="5000"')
    with pytest.raises(CoefficientFileError, match="n = 5000 taps exceeds"):
        load_xml(p)


def test_a_50_mb_file_is_refused_without_reading_it(tmp_path, good_xml):
    head, tail = good_xml.split("</taps>")
    big = tmp_path / "big.xml"
    with big.open("w") as f:
        f.write(head.replace('n="474"', 'n="4000000"'))
        chunk = " 0.000123456789" * 10_000
        for _ in range(50_000_000 // len(chunk) + 1):
            f.write(chunk)
        f.write("</taps>" + tail)
    assert big.stat().st_size > 50e6
    tracemalloc.start()
    try:
        with pytest.raises(CoefficientFileError, match="MB is larger than"):
            load_xml(big)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 1e6  # bytes: not the file, let alone its parse tree


@pytest.mark.parametrize(("value", "says"), [('"x"', "order = 'x'"), ("1.9", "order = 1.9"),
                                             ("true", "order = True"), ("3", "order must be")])
def test_a_bad_order_in_a_modes_file_names_the_file_and_the_field(tmp_path, value, says):
    p = tmp_path / "modes.toml"
    p.write_text(f"[[mode]]\nname = 'swing'\nomega_rad_s = 2.58\nxi = 0.01\norder = {value}\n")
    with pytest.raises(ValueError, match=says) as e:
        ModalSet.load(p)
    assert str(p) in str(e.value) and "mode 1" in str(e.value)


def test_design_time_check_names_what_keeps_a_shaper_off_the_board(capsys):
    ok = default_shaper()
    assert board_compatibility(ok) == []
    long = Shaper(np.full(4717, 1 / 4717), 0.001)  # what `design --ts 0.001` gives
    problems = warn_board_compatibility(long, "fine.xml")
    assert len(problems) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2 and all(x.startswith("warning: fine.xml cannot be uploaded") for x in err)
    assert "4717 taps exceed the board's limit of 4096" in err[1]
    assert "--ts 0.01" in err[0]


@pytest.fixture
def homed(tmp_path):
    with VirtualBoard(flash=tmp_path / "flash.bin", lockstep=True) as vb:
        with BeltClient(vb.port) as belt:
            belt.home()
        yield vb


def status(port):
    with BeltClient(port) as belt:
        return belt.status()


def test_stream_csv_checks_every_angle_before_sending_any(homed, tmp_path, capsys):
    csv = tmp_path / "angles.csv"
    csv.write_text("10\n20\n1e30\n30\n")
    assert main(["stream", "--csv", str(csv), "--unpaced", "--port", homed.port]) == 2
    err = capsys.readouterr().err
    assert str(csv) in err and "row 3" in err
    assert status(homed.port)["frames"] == "0"
    csv.write_text("10\n20\n30\n")
    assert main(["stream", "--csv", str(csv), "--unpaced", "--port", homed.port]) == 0
    assert status(homed.port)["frames"] == "3"


def test_a_shaper_for_another_sample_time_is_not_uploaded(homed, tmp_path, capsys):
    before = status(homed.port)
    five_ms = save_xml(Shaper(default_shaper().taps, 0.005), tmp_path / "5ms.xml")
    assert main(["upload", str(five_ms), "--port", homed.port]) == 2
    assert "--ts 0.01" in capsys.readouterr().err
    with BeltClient(homed.port) as belt:
        contract = belt.board.tick_us is not None
        with pytest.raises(DeviceError, match="10 ms tick"):
            belt.upload(Shaper(default_shaper().taps, 0.005))
    after = status(homed.port)
    assert (after["crc"], after["ts_us"]) == (before["crc"], before["ts_us"])
    if contract:  # older firmware counts the client's resynchronising empty line as an error
        assert after["errors"] == before["errors"]  # the board saw nothing
