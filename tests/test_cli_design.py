import json
import re

import numpy as np
from oracles import feasible, residual_vibration

from flyingbelt.cli import main
from flyingbelt.modes import ModalSet
from flyingbelt.shaping.coeffs import load_xml


def test_design_json_and_xml(tmp_path, capsys):
    out = tmp_path / "shaper.xml"
    args = ["design", "--omega", "2.58", "3.55", "--xi", "0.01", "0.01", "--ts", "0.01",
            "--sf", "0.15", "-o", str(out), "--json"]
    assert main(args) == 0
    doc = json.loads(capsys.readouterr().out)  # nothing but JSON on stdout (no HiGHS banner)
    assert {"n_min", "n", "ts_s", "duration_s", "h2_norm_sq", "taps"} <= set(doc)
    assert doc["n"] == doc["n_min"] + round(0.15 * doc["n_min"]) == len(doc["taps"])
    assert doc["duration_s"] == (doc["n"] - 1) * 0.01
    s = load_xml(out)
    np.testing.assert_allclose(s.taps, doc["taps"], atol=1e-9)


def test_design_from_a_modes_file(tmp_path, capsys):
    f = tmp_path / "modes.toml"
    ModalSet.from_arrays([2.6, 3.7], 0.01, ["swing", "torsion"]).save(f)
    assert main(["design", "--modes", str(f), "--time-optimal"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert main(["design", "--modes", str(f), "--time-optimal", "--json"]) == 0
    taps = np.array(json.loads(capsys.readouterr().out)["taps"])
    modes = [(2.6, 0.01, 1), (3.7, 0.01, 1)]
    # the printed length is the shortest that meets the conditions (scipy's LP, own rows)
    n_min = int(re.search(r"n_min = (\d+) taps \(([\d.]+) s\)", lines[1]).group(1))
    assert n_min == taps.size
    assert feasible(modes, n_min, 0.01) and not feasible(modes, n_min - 1, 0.01)
    for (w, xi, _), name in zip(modes, ("swing", "torsion"), strict=True):
        row = next(ln for ln in lines if ln.split()[0] == name)
        got = re.search(r"omega ([\d.]+) rad/s, xi ([\d.]+): residual (\S+), residual <= 5 % "
                        r"for ([\d.]+)\.\.([\d.]+) rad/s", row)
        assert got, row
        assert float(got.group(1)) == w and float(got.group(2)) == xi
        assert float(got.group(3)) <= 1e-9 and residual_vibration(taps, 0.01, w, xi) <= 1e-9
        lo, hi = float(got.group(4)), float(got.group(5))
        assert lo < w < hi
        # the printed band is where V ≤ 5 %, to its printed digits
        inside = [residual_vibration(taps, 0.01, x, xi) for x in np.linspace(lo + 2e-3,
                                                                               hi - 2e-3, 200)]
        assert max(inside) <= 0.05
        assert residual_vibration(taps, 0.01, lo - 2e-3, xi) > 0.05
        assert residual_vibration(taps, 0.01, hi + 2e-3, xi) > 0.05


def test_design_errors_name_the_quantity(capsys):
    assert main(["design", "--omega", "2.58", "--sf", "2"]) == 2
    assert "s_f must be in [0, 1]" in capsys.readouterr().err
    assert main(["design", "--omega", "2.58", "3.55", "--xi", "0.1", "0.1", "0.1"]) == 2
    assert "--xi values" in capsys.readouterr().err
    assert main(["design"]) == 2
    assert "--omega" in capsys.readouterr().err


def test_design_turn_robust(tmp_path, capsys):
    out = tmp_path / "turns.xml"
    assert main(["design", "--omega", "2.5748", "3.7333", "--max-turn", "180", "-o", str(out),
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert 0 < doc["turn_residual"] <= 0.02  # the design's default level
    assert "turn node" in doc["residual"] and "swing" in doc["residual"]
    s = load_xml(out)
    assert s.duration_s > 5.0  # longer than the plain H2 shaper (4.6 s): the price
    assert main(["design", "--omega", "2.5748", "--max-turn", "nan"]) == 2
    assert "max_move_rad" in capsys.readouterr().err
