import math

import pytest

from flyingbelt.params import PAPER_TOML, BeltParams, load_belt
from flyingbelt.units import DEG


def test_defaults_are_the_papers_table(paper):
    assert paper.cable_lengths_m == (1.5, 1.5, 1.5)
    assert (paper.r1_m, paper.r2_m, paper.m2_kg, paper.c2_m) == (0.32, 0.15, 0.147, 0.015)
    assert paper.J2_kgm2 == (0.0015, 0.0018, 0.0033)
    # the dataclass defaults and the TOML defaults table agree
    assert BeltParams() == paper


def test_toml_round_trip(tmp_path):
    p = BeltParams(cable_lengths_m=(1.4, 1.5, 1.6), kappa_rad=30 * DEG, name="other")
    f = tmp_path / "b.toml"
    f.write_text(p.to_toml())
    q = BeltParams.from_toml(f)
    assert q.cable_lengths_m == p.cable_lengths_m and q.name == "other"
    assert math.isclose(q.kappa_rad, p.kappa_rad, rel_tol=1e-15)


@pytest.mark.parametrize(("change", "words"), [
    ({"cable_lengths_m": (1.5, 0.1, 1.5)}, ["l^B", "|r1 - r2|", "0.17"]),
    ({"m2_kg": 0.0}, ["m2_kg", "> 0", "0.0"]),
    ({"m2_kg": -1.0}, ["m2_kg", "-1.0"]),
    ({"J2_kgm2": (0.001, -0.001, 0.002)}, ["J2_kgm2", "positive definite"]),
    ({"J2_kgm2": (0.001, 0.001, 0.003)}, ["triangle", "Jx + Jy >= Jz"]),
    ({"c2_m": 0.2}, ["c2_m", "r2_m"]),
    ({"r1_m": float("nan")}, ["r1_m", "finite"]),
])
def test_invalid_parameters_name_the_quantity(change, words):
    with pytest.raises(ValueError) as e:
        BeltParams(**change)
    for w in words:
        assert w in str(e.value)


def test_toml_errors_name_the_key(tmp_path):
    text = PAPER_TOML.read_text().replace("r2_m = 0.15", "r2 = 0.15")
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['r2'\]"):
        load_belt(f)
    f.write_text("this is = = not toml")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_belt(f)
    with pytest.raises(FileNotFoundError, match=r"nope\.toml"):
        load_belt(tmp_path / "nope.toml")


def test_frozen(paper):
    with pytest.raises(AttributeError):
        paper.m2_kg = 1.0
