"""The virtual board is rebuilt when any file its build compiles changes."""

from flyingbelt.device.virtual import _sources
from flyingbelt.params import REPO_ROOT


def test_every_firmware_source_is_watched():
    firmware = REPO_ROOT / "firmware"
    every = {p.resolve() for p in firmware.rglob("*")
             if p.suffix in (".cpp", ".h", ".ino") and p.is_file()
             and "fuzz_corpus" not in p.parts}
    watched = {p.resolve() for p in _sources()}
    assert every - watched == set()
    assert (firmware / "host" / "CMakeLists.txt").resolve() in watched
