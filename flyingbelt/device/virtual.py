"""The virtual board: the firmware core built for the host (CMake + g++), on a pty.

``VirtualBoard()`` builds ``firmware/host`` if needed (or if a source is newer than the
binary), starts it and reads its port from its first line. ``FLYINGBELT_VIRTUAL_BOARD=PATH``
runs that prebuilt board instead (another firmware build, without rebuilding this one).
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from flyingbelt.params import REPO_ROOT

HOST_DIR = REPO_ROOT / "firmware" / "host"
BUILD_DIR = REPO_ROOT / "build" / "host"
BINARY = BUILD_DIR / "fb_virtual_board"


def _sources() -> list[Path]:
    """Every file the host build compiles: the core, the sketch and its host stand-ins."""
    firmware = REPO_ROOT / "firmware"
    dirs = (HOST_DIR, HOST_DIR / "arduino", HOST_DIR / "wifi_secrets", firmware / "core",
            firmware / "flyingbelt")
    code = [p for d in dirs for p in d.iterdir()
            if p.suffix in (".cpp", ".h", ".ino") and p.is_file()]
    return [*code, HOST_DIR / "CMakeLists.txt"]


def build(force: bool = False) -> Path:
    """Build the host firmware (virtual board, tests, benchmark); returns the board binary."""
    if os.environ.get("FLYINGBELT_VIRTUAL_BOARD"):
        return Path(os.environ["FLYINGBELT_VIRTUAL_BOARD"])
    newest = max(p.stat().st_mtime for p in _sources())
    if force or not BINARY.exists() or BINARY.stat().st_mtime < newest:
        for cmd in (["cmake", "-S", str(HOST_DIR), "-B", str(BUILD_DIR)],
                    ["cmake", "--build", str(BUILD_DIR), "-j", "2"]):
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                raise RuntimeError(f"building the virtual board failed ({' '.join(cmd)}):\n"
                                   f"{r.stdout[-2000:]}\n{r.stderr[-2000:]}")
    return BINARY


class VirtualBoard:
    """A running virtual board; ``port`` is its pty (or ``link``, a stable symlink)."""

    def __init__(self, flash: str | Path | None = None, lockstep: bool = False,
                 link: str | Path | None = None, trace: str | Path | None = None) -> None:
        self.flash, self.lockstep, self.link, self.trace = flash, lockstep, link, trace
        self.proc: subprocess.Popen | None = None
        self.port = ""

    def start(self) -> VirtualBoard:
        args = [str(build())]
        for flag, value in (("--flash", self.flash), ("--link", self.link),
                            ("--trace", self.trace)):
            if value is not None:
                args += [flag, str(value)]
        if self.lockstep:
            args.append("--lockstep")
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, text=True)
        first = self.proc.stdout.readline().strip()
        if not first.startswith("PORT "):
            self.stop()
            raise RuntimeError(f"the virtual board did not start: {first!r}")
        self.port = first.split(" ", 1)[1]
        return self

    def stop(self) -> None:
        if self.proc is not None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
            self.proc = None

    def restart(self) -> VirtualBoard:
        self.stop()
        return self.start()

    def __enter__(self) -> VirtualBoard:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


def firmware_vs_shaper(trace: str | Path, shaper, n_frames: int):
    """The last ``n_frames`` ticks of a ``--trace`` file, the Python shaper's output on the
    same limiter steps, and their largest difference [steps]."""
    import numpy as np

    rows = np.genfromtxt(trace, delimiter=",", names=True)[-n_frames:]
    expected = shaper.filter(rows["target_steps"], initial=0.0)
    return rows, expected, float(np.max(np.abs(rows["shaped_steps"] - expected)))


def firmware_vs_follower(trace: str | Path, n_frames: int, v_max_deg_s: float = 180.0,
                         a_max_deg_s2: float = 720.0, steps_per_rev: int | None = None):
    """The stage's positions in the last ``n_frames`` ticks of a ``--trace`` file against the
    Python follower (``planning.follow_steps``) on the firmware's own shaped output, and their
    largest difference [steps]. The move must start from rest."""
    import numpy as np

    from flyingbelt.planning import STEPS_PER_REV, follow_steps

    rows = np.genfromtxt(trace, delimiter=",", names=True)[-n_frames:]
    per_deg = (steps_per_rev or STEPS_PER_REV) / 360.0
    # the firmware rounds half away from zero (lroundf)
    targets = np.sign(rows["shaped_steps"]) * np.floor(np.abs(rows["shaped_steps"]) + 0.5)
    # and takes the unrounded output as the smooth reference (the trace's 4 decimals of it)
    pos, _ = follow_steps(targets, rows["target_steps"], v_max_deg_s * per_deg,
                          a_max_deg_s2 * per_deg, smooth_steps=rows["shaped_steps"])
    return rows, pos, float(np.max(np.abs(rows["motor_steps"] - pos)))
