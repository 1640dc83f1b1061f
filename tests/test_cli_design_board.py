"""`flyingbelt design` says at design time when the file it writes cannot go to the board (its
10 ms tick, at most 4096 taps), and still writes it."""

from flyingbelt.cli import main
from flyingbelt.shaping.coeffs import load_xml


def test_a_shaper_the_board_cannot_run_is_named_at_design_time(tmp_path, capsys):
    out = tmp_path / "fast.xml"
    assert main(["design", "--omega", "2.58", "3.55", "--xi", "0.01", "--ts", "0.001",
                 "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert load_xml(out, max_taps=10_000).n > 4096  # written all the same
    assert f"warning: {out} cannot be uploaded to the board" in err
    assert "4096" in err and "10 ms" in err


def test_a_board_shaper_gets_no_warning(tmp_path, capsys):
    assert main(["design", "--omega", "2.58", "3.55", "--xi", "0.01",
                 "-o", str(tmp_path / "ok.xml")]) == 0
    assert "cannot be uploaded" not in capsys.readouterr().err
