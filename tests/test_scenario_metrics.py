"""The PTP metrics on signals with known answers, and the main job end to end."""

import csv
import math

import numpy as np
import pytest

from flyingbelt.cli import main
from flyingbelt.scenarios import pkpk, rms, settle_time


def test_sine_pkpk_and_rms():
    t = np.linspace(0, 10, 100_001)
    y = 2.0 * np.sin(2 * np.pi * t) + 0.3  # whole periods, an offset
    assert pkpk(y) == pytest.approx(4.0, rel=1e-6)
    assert rms(y) == pytest.approx(2.0 / math.sqrt(2), rel=1e-4)


def test_settle_time_of_a_decay():
    t = np.linspace(0, 30, 300_001)
    tau, a, tol = 2.0, 5.0, 0.5
    y = a * np.exp(-t / tau) * np.cos(40 * t)  # fast oscillation under a known envelope
    # the envelope crosses tol at tau·ln(a/tol); the last peak above tol is within a period
    assert settle_time(t, y, tol) == pytest.approx(tau * math.log(a / tol), abs=2 * np.pi / 40)
    assert settle_time(t, np.sin(t), 0.5) == math.inf
    assert settle_time(t, 0.1 * np.ones_like(t), 0.5) == 0.0


def test_reproduce_writes_every_output(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path)]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    assert names == {"table.md", "table.csv", "table_extended.csv", "table_ideal.md", "ptp.png",
                     "frf.png", "sensitivity.png", "shaper.xml", "shaper_turns.xml",
                     "firmware_trace.csv"}
    with open(tmp_path / "table.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["strategy", "torsion_pkpk_deg", "torsion_rms_deg",
                             "nutation_pkpk_deg", "nutation_rms_deg", "actuator_transit_s",
                             "belt_transit_s"]
    by = {r["strategy"]: r for r in rows}
    assert set(by) == {"constant_velocity", "polynomial", "time_optimal", "h2"}
    # shaping beats constant velocity, and the constant-velocity move takes 180/60 = 3 s
    assert float(by["h2"]["torsion_pkpk_deg"]) < float(by["constant_velocity"]["torsion_pkpk_deg"])
    assert float(by["constant_velocity"]["actuator_transit_s"]) == pytest.approx(3.0, abs=0.15)
    with open(tmp_path / "table_extended.csv") as f:
        extended = {r["strategy"]: r for r in csv.DictReader(f)}
    assert set(extended) == set(by) | {"h2_turns", "move_aware_swift (ours)"}
    # the move-aware default's large class: the turn's swing cancelled, unlike the paper's H2
    assert float(extended["move_aware_swift (ours)"]["torsion_pkpk_deg"]) < \
        0.1 * float(by["h2"]["torsion_pkpk_deg"])
    assert float(extended["h2"]["twist_pkpk_deg"]) < float(by["h2"]["torsion_pkpk_deg"])
    out = capsys.readouterr().out
    assert "(57.2)" in out  # the paper's column beside ours
    assert "| move_aware_swift (ours) |" in out
    for actuator in ("(ideal joint;", "(stepper model;"):
        block = out.split(actuator)[1].split("residual torsion")[0]
        assert ": met" in block.split("h2_turns")[1].splitlines()[0], block
        assert ": not met" in block.split("  h2 ")[1].splitlines()[0], block
    stage = float(out.split("stage vs Python follower: max ")[1].split()[0])
    assert stage <= 1  # the firmware's follower and the Python model, to the step
    diff = float(out.split("firmware FIR vs Python shaper: max ")[1].split()[0])
    assert diff < 0.5  # the simulated ESP32 shapes as the package does, within half a step
