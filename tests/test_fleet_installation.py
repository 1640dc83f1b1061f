"""The installation file: every problem named (file, entry, key, value), passwords kept out."""

import math

import pytest

from flyingbelt.fleet.installation import DEFAULT_FILE, load_installation, load_secrets


def write(tmp_path, text):
    p = tmp_path / "inst.toml"
    p.write_text(text)
    return p


BELT = '[[belt]]\nid = "1"\nx_m = 0.0\ny_m = 0.0\n'


def test_default_installation_is_valid():
    inst = load_installation(DEFAULT_FILE)
    assert len(inst.belts) == 20 and len(inst.cameras) == 2
    assert inst.belt("7").user == "belt-7"
    assert inst.secrets_path().name == "secrets.toml"
    assert "password" not in DEFAULT_FILE.read_text().lower().replace("passwords", "")


@pytest.mark.parametrize(("text", "message"), [
    ("", "no \\[\\[belt\\]\\] listed"),
    (BELT + "colour = 1\n", "belt #1: unknown key"),
    (BELT + BELT, "duplicate belt id"),
    ('[[belt]]\nid = "a/b"\nx_m = 0\ny_m = 0\n', "belt id must be"),
    ('[[belt]]\nid = "1"\ny_m = 0\n', "x_m is missing"),
    (BELT + "home_deg = 400\n", "home_deg must be a number in \\[-360, 360\\], got 400"),
    ("[broker]\nport = 0\n" + BELT, "port must be a number in \\[1, 65535\\]"),
    ("[fleet]\nsilence_s = 0\n" + BELT, "silence_s must be"),
    (BELT + '[[camera]]\nid = "c"\nx_m = 0\ny_m = 0\nf_px = -1\n', "f_px must be"),
    ("[[belt]\n", "not valid TOML"),
])
def test_bad_installations_are_named(tmp_path, text, message):
    with pytest.raises(ValueError, match=message):
        load_installation(write(tmp_path, text))


def test_camera_pose_maps_pixels_to_the_floor(tmp_path):
    inst = load_installation(write(tmp_path, BELT + '[[camera]]\nid = "c"\nx_m = 2.0\n'
                                   'y_m = 1.0\nyaw_deg = 90\nrange_m = 5\n'))
    cam = inst.cameras[0]
    for x, y in ((2.5, 1.0), (2.0, 3.0), (0.5, -0.5)):
        u, v = cam.model.world_to_pixel(*cam.to_local(x, y))
        fx, fy = cam.to_floor(u, v)
        assert math.hypot(fx - x, fy - y) < 1e-9
    assert cam.to_floor(*cam.model.world_to_pixel(*cam.to_local(8.0, 1.0))) is None  # range


def test_missing_secrets_say_how_to_make_them(tmp_path):
    with pytest.raises(FileNotFoundError, match="fleet broker"):
        load_secrets(tmp_path / "nope.toml")
