import json
import tomllib

import numpy as np
import pytest
from oracles import residual_vibration

from flyingbelt.cli import main
from flyingbelt.modes import ModalSet


def test_identify_json_and_modes_file_feed_design(tmp_path, capsys):
    out = tmp_path / "modes.toml"
    assert main(["identify", "data/logs/decay_paper.csv", "--json", "-o", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    m = doc["modes"][0]
    assert {"name", "omega_rad_s", "xi", "omega_ci_rad_s"} <= set(m)
    assert m["omega_ci_rad_s"][0] <= m["omega_rad_s"] <= m["omega_ci_rad_s"][1]
    with open("data/logs/truth.toml", "rb") as f:
        truth = [m["omega_rad_s"] for m in tomllib.load(f)["mode"]]
    modes = ModalSet.load(out)
    assert len(modes) == 2  # the swing pair is one mode in 120 s, and the torsion
    for md, m in zip(modes, doc["modes"], strict=True):
        assert md.band == pytest.approx(tuple(m["omega_ci_rad_s"]), rel=1e-12)
        assert md.omega == pytest.approx(min(truth, key=lambda w: abs(w - md.omega)), rel=1.2e-3)
    assert main(["design", "--modes", str(out), "--bands", "--json"]) == 0
    taps = np.array(json.loads(capsys.readouterr().out)["taps"])
    for md in modes:  # the band-robust shaper keeps V ≤ 5 % across each identified band
        band = np.linspace(*md.band, 41)
        assert max(residual_vibration(taps, 0.01, w, md.xi) for w in band) <= 0.05


def test_period_log_xi_is_null(capsys):
    assert main(["identify", "data/logs/periods_paper.csv", "--json"]) == 0
    assert all(m["xi"] is None for m in json.loads(capsys.readouterr().out)["modes"])


def test_missing_log_is_a_clear_error(capsys):
    assert main(["identify", "nope.csv"]) == 2
    assert "log not found: nope.csv" in capsys.readouterr().err
