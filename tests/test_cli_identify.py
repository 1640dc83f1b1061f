import json

from flyingbelt.cli import main
from flyingbelt.modes import ModalSet


def test_identify_json_and_modes_file_feed_design(tmp_path, capsys):
    out = tmp_path / "modes.toml"
    assert main(["identify", "data/logs/decay_paper.csv", "--json", "-o", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    m = doc["modes"][0]
    assert {"name", "omega_rad_s", "xi", "omega_ci_rad_s"} <= set(m)
    assert m["omega_ci_rad_s"][0] <= m["omega_rad_s"] <= m["omega_ci_rad_s"][1]
    modes = ModalSet.load(out)
    assert all(md.band is not None for md in modes)
    assert main(["design", "--modes", str(out), "--bands", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["n"] > 0


def test_period_log_xi_is_null(capsys):
    assert main(["identify", "data/logs/periods_paper.csv", "--json"]) == 0
    assert all(m["xi"] is None for m in json.loads(capsys.readouterr().out)["modes"])


def test_missing_log_is_a_clear_error(capsys):
    assert main(["identify", "nope.csv"]) == 2
    assert "log not found: nope.csv" in capsys.readouterr().err
