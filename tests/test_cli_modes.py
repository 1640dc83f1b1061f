import json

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


def test_modes_table_mentions_the_paper(capsys):
    assert main(["modes"]) == 0
    out = capsys.readouterr().out
    assert "torsion" in out and "3.55" in out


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
