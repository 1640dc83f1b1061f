import json

import numpy as np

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
    out = capsys.readouterr().out
    assert "time_optimal" in out and "swing" in out and "torsion" in out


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
