import json
import math

import pytest

from flyingbelt.cli import main


def test_modes_json_is_sorted_and_complete(capsys, paper_linear):
    assert main(["modes", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    modes = doc["modes"]
    assert [m["omega_rad_s"] for m in modes] == sorted(m["omega_rad_s"] for m in modes)
    assert {"name", "omega_rad_s", "f_hz", "xi"} <= set(modes[0])
    for m in modes:
        assert m["f_hz"] == pytest.approx(m["omega_rad_s"] / (2 * 3.141592653589793))
    assert [m["name"] for m in modes][-1] == "torsion"


def test_modes_table_prints_the_models_modes(capsys, paper_linear):
    assert main(["modes"]) == 0
    lines = capsys.readouterr().out.splitlines()
    nutation = float(lines[0].split("nutation")[1].split()[0])
    assert nutation == pytest.approx(math.degrees(paper_linear.eq.theta2), abs=1e-3)
    rows = [ln for ln in lines if ln.startswith(("swing", "torsion"))]
    assert len(rows) == len(paper_linear.modes)
    for row, mode in zip(rows, paper_linear.modes, strict=True):
        *words, omega, f_hz, period, xi = row.split()
        assert " ".join(words) == mode.name
        assert float(omega) == pytest.approx(mode.omega, abs=6e-5)
        assert float(f_hz) == pytest.approx(mode.omega / (2 * math.pi), abs=6e-5)
        assert float(period) == pytest.approx(2 * math.pi / mode.omega, abs=6e-5)
        assert float(xi) == pytest.approx(mode.xi, abs=6e-5)


def test_other_belt_file(tmp_path, capsys, paper):
    f = tmp_path / "long.toml"
    f.write_text(paper.replace(cable_lengths_m=(3.0, 3.0, 3.0)).to_toml())
    assert main(["modes", "--belt", str(f), "--json"]) == 0
    slow = json.loads(capsys.readouterr().out)["modes"][0]["omega_rad_s"]
    assert slow < 2.0  # a longer pendulum swings slower


def test_bad_belt_file_is_a_clear_error(tmp_path, capsys):
    f = tmp_path / "bad.toml"
    f.write_text("name = 'x'\n")
    assert main(["modes", "--belt", str(f)]) == 2
    assert "missing section [geometry]" in capsys.readouterr().err
