"""``flyingbelt twin``: the table, plots and video it writes; bad input refused before anything
is written."""

import csv
import math

import cv2

from flyingbelt.cli import main


def test_the_twin_writes_its_table_plots_and_video(tmp_path, capsys):
    out = tmp_path / "twin"
    rc = main(["twin", "--duration", "8", "--strategies", "none", "h2", "--out", str(out),
               "--no-progress", "--video-format", "avi"])
    assert rc == 0
    printed = capsys.readouterr().out
    assert "| none | BoardModel |" in printed and "| h2 | BoardModel |" in printed
    assert "faster than real time" in printed
    rows = list(csv.DictReader((out / "twin_table.csv").open()))
    assert [r["strategy"] for r in rows] == ["none", "h2"]
    for r in rows:
        assert math.isfinite(float(r["facing_rms_deg"])) and float(r["lag_s"]) >= 0
    assert (out / "twin_table.md").read_text().count("\n") == 4
    for png in ("twin_facing.png", "twin_vibration.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    cap = cv2.VideoCapture(str(out / "twin.avi"))
    ok, frame = cap.read()
    assert ok and frame.shape[:2] == (480, 640)
    assert cap.get(cv2.CAP_PROP_FRAME_COUNT) == 80  # 8 s at 10 frames/s
    cap.release()


def test_an_unknown_strategy_is_refused_and_nothing_written(tmp_path, capsys):
    out = tmp_path / "twin"
    assert main(["twin", "--strategies", "h2", "fastest", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "unknown strategy 'fastest'" in err and "move_aware_direct" in err
    assert not out.exists()


def test_a_negative_duration_is_refused(tmp_path, capsys):
    out = tmp_path / "twin"
    assert main(["twin", "--duration", "-5", "--out", str(out)]) == 2
    assert "--duration must be > 0 s, got -5" in capsys.readouterr().err
    assert not out.exists()


def test_two_belts_get_a_row_each(tmp_path, capsys):
    out = tmp_path / "twin"
    rc = main(["twin", "--duration", "6", "--strategies", "none", "--belt", "0,0", "--belt",
               "2.5,1.5", "--out", str(out), "--no-progress", "--no-video"])
    assert rc == 0
    rows = list(csv.DictReader((out / "twin_table.csv").open()))
    assert [r["strategy"] for r in rows] == ["none @ b1", "none @ b2"]
    assert rows[0]["facing_rms_deg"] != rows[1]["facing_rms_deg"]


def test_a_belt_outside_the_room_or_unreadable_is_refused(tmp_path, capsys):
    out = tmp_path / "twin"
    assert main(["twin", "--belt", "5,0", "--out", str(out)]) == 2
    assert "belt 1 at (5, 0) m is not inside" in capsys.readouterr().err
    assert main(["twin", "--belt", "1;2", "--out", str(out)]) == 2
    assert "--belt takes an X,Y floor position [m], got '1;2'" in capsys.readouterr().err
    assert not out.exists()


def test_every_strategy_has_its_own_colour_in_the_video():
    from flyingbelt.twin.strategies import NAMES
    from flyingbelt.twin.video import COLORS

    assert len(set(COLORS[: len(NAMES)])) == len(NAMES) <= len(COLORS)
