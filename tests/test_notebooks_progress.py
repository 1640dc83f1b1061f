"""The workbook's long derivations show progress: a tqdm bar over their stages, shown when
they actually derive (a cached result returns at once, without a bar)."""

from __future__ import annotations

from flyingbelt.model import symbolic as S


def test_stages_are_counted_and_named(capsys):
    stage = S._stages("derive", ("first", "second"), progress=True)
    assert next(stage) == "first"
    assert next(stage) == "second"
    assert next(stage, None) is None
    err = capsys.readouterr().err
    assert "derive" in err and "2/2" in err and "second" in err


def test_a_derivation_is_cached_and_shows_its_bar_only_when_it_derives(capsys):
    calls = []

    @S._cached_derivation
    def derive(x, *, progress=False):
        calls.append(x)
        for _ in S._stages("toy", ("a",), progress):
            pass
        return [x]

    first = derive(3, progress=True)
    assert "toy" in capsys.readouterr().err
    assert derive(3) is first and derive(3, progress=True) is first
    assert capsys.readouterr().err == ""  # cached: no bar
    assert derive(4) == [4] and calls == [3, 4]
    assert capsys.readouterr().err == ""  # progress defaults to off

