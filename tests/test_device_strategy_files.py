"""Strategy coefficient files (a strategy, or one shaper as before), the firmware's generated
default header, and the CLI that writes and uploads them."""

import sys

import numpy as np
import pytest

from flyingbelt import quick
from flyingbelt.cli import main
from flyingbelt.device.strategies import DEFAULT_HEADER, default_strategy
from flyingbelt.device.strategy_files import (
    edges_steps,
    load_coefficients,
    save_strategy,
    strategy_c_header,
    strategy_problems,
    strategy_to_xml,
)
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.moves import MoveStrategy
from flyingbelt.shaping import Shaper
from flyingbelt.shaping.coeffs import CoefficientFileError, crc32_of_taps, load_xml, save_xml
from flyingbelt.units import DEG


def random_shaper(n: int, seed: int) -> Shaper:
    taps = np.random.default_rng(seed).random(n) + 0.05
    return Shaper(taps / taps.sum(), 0.01, kind="random")


def test_a_strategy_file_round_trips_every_class_and_edge(tmp_path):
    s = MoveStrategy((random_shaper(30, 1), random_shaper(50, 2), random_shaper(70, 3)),
                     (12.5 * DEG, 100 * DEG), "three")
    back = load_coefficients(save_strategy(s, tmp_path / "s.xml"))
    assert back.name == "three" and back.edges_rad == s.edges_rad
    for a, b in zip(back.shapers, s.shapers, strict=True):
        assert np.array_equal(a.taps.astype(np.float32), b.taps.astype(np.float32))
    assert edges_steps(back) == [round(12.5 / 360 * 10000), round(100 / 360 * 10000)]


def test_one_class_is_written_and_read_as_a_plain_shaper_file(tmp_path):
    shaper = random_shaper(40, 4)
    old = save_xml(shaper, tmp_path / "old.xml")  # a file from before strategies
    k1 = load_coefficients(old)
    assert len(k1.shapers) == 1 and k1.edges_rad == ()
    assert strategy_to_xml(k1) == old.read_text()  # and written back the same way
    assert np.array_equal(load_xml(old).taps, k1.shapers[0].taps)


def test_a_tampered_class_is_named(tmp_path):
    s = MoveStrategy((random_shaper(30, 5), random_shaper(50, 6)), (60 * DEG,))
    text = strategy_to_xml(s)
    crc = f"{crc32_of_taps(s.shapers[1].taps):08x}"
    bad = tmp_path / "bad.xml"
    bad.write_text(text.replace(crc, "00000000"))
    with pytest.raises(CoefficientFileError, match=r"class 2.*CRC-32 mismatch"):
        load_coefficients(bad)
    bad.write_text(text.replace(f'rad="{60 * DEG!r}"', 'rad="1.0 0.5"'))
    with pytest.raises(CoefficientFileError, match="2 shapers need 1 edges"):
        load_coefficients(bad)


def test_the_firmware_default_header_is_generated_from_the_default_file():
    strategy = default_strategy()
    assert DEFAULT_HEADER.read_text() == strategy_c_header(strategy), \
        "regenerate: flyingbelt header --strategy data/default_strategy.xml " \
        "-o firmware/core/default_strategy.h"
    text = DEFAULT_HEADER.read_text()
    taps = np.concatenate([s.taps for s in strategy.shapers]).astype(np.float32)
    assert f"DEFAULT_STRATEGY_CRC32 0x{crc32_of_taps(taps):08x}u" in text
    assert strategy.taps_per_tick * 4 <= 16 * 1024  # flash: the taps fit the router's pool


@pytest.mark.skipif(quick(), reason="designs for ~30 s (FLYINGBELT_QUICK=0 runs it)")
def test_the_default_file_is_the_best_strategy_designed_for_the_paper_belt():
    from flyingbelt.device.strategies import DEFAULT_STRATEGY, design_default

    fresh = design_default()
    stored = default_strategy()
    assert stored.name == DEFAULT_STRATEGY and stored.edges_rad == fresh.edges_rad
    for a, b in zip(stored.shapers, fresh.shapers, strict=True):
        assert a.n == b.n and np.max(np.abs(a.taps - b.taps)) < 1e-6


def test_design_and_upload_a_strategy_from_the_command_line(tmp_path, capsys, monkeypatch):
    h2 = tmp_path / "h2.xml"
    assert main(["design", "--strategy", "h2", "--omega", "2.58", "3.55", "--xi", "0.01",
                 "-o", str(h2)]) == 0
    assert load_xml(h2).n == 474  # one class: the shaper file every board takes
    assert main(["design", "--strategy", "h2", "--omega", "2.58", "--time-optimal"]) != 0
    assert "--strategy h2 cannot be combined with --time-optimal" in capsys.readouterr().err
    three = save_strategy(MoveStrategy((random_shaper(30, 7), random_shaper(60, 8),
                                        random_shaper(90, 9)), (10 * DEG, 50 * DEG), "three"),
                          tmp_path / "three.xml")
    with VirtualBoard(flash=tmp_path / "f.bin", lockstep=True) as vb:
        monkeypatch.setattr(sys, "argv", ["flyingbelt"])
        assert main(["upload", "--port", vb.port, str(three)]) == 0
        assert "three, 3 classes of 30+60+90 taps" in capsys.readouterr().out
        assert main(["status", "--port", vb.port, "--json"]) == 0
        out = capsys.readouterr().out
    assert '"classes": 3' in out and '"class_taps": [30, 60, 90]' in out


def test_the_design_command_offers_every_strategy_a_board_can_be_given():
    from flyingbelt.cli import build_parser
    from flyingbelt.device.strategies import STRATEGIES

    args = build_parser().parse_args(["design", "--strategy", "h2"])
    assert args.strategy == "h2"
    for name in STRATEGIES:
        assert build_parser().parse_args(["design", "--strategy", name]).strategy == name


def test_edges_that_fall_on_one_whole_step_are_named():
    # the board's step is 0.036°: 20° and 20.01° are the same step (556), an empty class
    shapers = (random_shaper(20, 1), random_shaper(30, 2), random_shaper(40, 3))
    same = MoveStrategy(shapers, (20 * DEG, 20.01 * DEG))
    assert edges_steps(same) == [round(20 / 360 * 10000)] * 2
    assert any("not increasing" in p for p in strategy_problems(same))
    apart = MoveStrategy(shapers, (20 * DEG, 20.05 * DEG))  # 556 and 557
    assert strategy_problems(apart) == []
