"""``flyingbelt design --classic``: a classic shaper for one mode, digitized, as a coefficient
file like any other design."""

import json
import math

import numpy as np
import pytest

from flyingbelt.cli import main
from flyingbelt.cli.design import CLASSIC
from flyingbelt.shaping.coeffs import load_xml

W, XI, TS = 2.3, 0.03, 0.01


def test_classic_zvd_file_keeps_the_shaper_sum_and_delay(tmp_path, capsys):
    out = tmp_path / "zvd.xml"
    assert main(["design", "--classic", "zvd", "--omega", str(W), "--xi", str(XI),
                 "--ts", str(TS), "-o", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    s = load_xml(out)
    assert s.kind == "zvd" and s.n == doc["n"] and s.modes[0].omega == W and s.modes[0].xi == XI
    # ZVD: 1, 2K, K² over (1 + K)² at 0, T/2, T (T the damped period): delay Σ A t
    k = math.exp(-XI * math.pi / math.sqrt(1 - XI * XI))
    period = 2 * math.pi / (W * math.sqrt(1 - XI * XI))
    delay = (2 * k * period / 2 + k * k * period) / (1 + k) ** 2
    assert s.centroid_s == pytest.approx(delay, abs=1e-6)  # float32 taps in the file
    assert s.duration_s == pytest.approx(period, abs=TS)
    assert s.sensitivity(W, XI)[0] < 2e-3  # digitizing costs a little of the zero


@pytest.mark.parametrize("flag", sorted(CLASSIC))
def test_every_classic_shaper_is_reachable(flag, tmp_path, capsys):
    out = tmp_path / f"{flag}.xml"
    assert main(["design", "--classic", flag, "--omega", "2.58", "--xi", "0.1",
                 "-o", str(out)]) == 0
    text = capsys.readouterr().out
    s = load_xml(out)
    assert s.kind == CLASSIC[flag] and s.kind in text and "written" in text
    assert np.all(s.taps >= 0) and s.taps.sum() == pytest.approx(1, abs=1e-6)
    # at the design frequency: 5 % for EI and 3-hump EI (a hump there), 0 for the others
    expected = 0.05 if flag in ("ei", "3hei") else 0.0
    assert s.sensitivity(2.58, 0.1)[0] == pytest.approx(expected, abs=3e-3)


@pytest.mark.parametrize(("extra", "match"), [
    (["--omega", "2.58", "3.55"], "shapes one mode; got 2"),
    (["--omega", "2.58", "--sf", "0.2"], "cannot be combined with --sf"),
    (["--omega", "2.58", "--time-optimal"], "cannot be combined with --time-optimal"),
    (["--omega", "2.58", "--max-turn", "90"], "cannot be combined with --max-turn"),
    (["--omega", "2.58", "--order", "zv"], "cannot be combined with --order"),
    (["--omega", "2.58", "--ts", "2.0"], "Ts = 2.0 s must be below half the shortest period"),
])
def test_classic_refuses_what_it_cannot_honour(extra, match, capsys):
    assert main(["design", "--classic", "ei", *extra]) == 2
    assert match in capsys.readouterr().err


def test_the_default_design_is_unchanged_by_the_classic_option(capsys):
    base = ["design", "--omega", "2.58", "3.55", "--xi", "0.01", "--json"]
    assert main(base) == 0
    default = json.loads(capsys.readouterr().out)
    assert main([*base, "--sf", "0.15"]) == 0
    explicit = json.loads(capsys.readouterr().out)
    assert default["s_f"] == 0.15 and default["taps"] == explicit["taps"]
