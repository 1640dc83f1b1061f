"""The app's settings on disk, in the project's own TOML formats, written atomically:

* ``app.toml``   — this installation: the board's port, the camera source and range, the speed
  and acceleration limits, tracking on/off, the design options, the belt's file (its model
  gives the simulated move) and the stopwatch trials;
* ``vision.toml`` — what ``flyingbelt track --config`` reads (``flyingbelt.vision.config``):
  centre, home direction, region of interest, deadband, idle angle and delay;
* ``modes.toml`` — the identified modes (``flyingbelt design --modes`` reads it).

A file that cannot be read is never overwritten: it is renamed ``<name>.unreadable`` (kept for
a person to look at) and the defaults are shown, with a message saying so.
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import tomli_w

from flyingbelt.app.fields import FieldError, Limits
from flyingbelt.io import atomic_write_text
from flyingbelt.modes import ModalSet
from flyingbelt.vision.config import VisionConfig, load_config

#: The port name that means "start a simulated ESP32 (the virtual board)".
SIMULATED = "simulated ESP32"

APP_LIMITS = {
    "range_m": Limits("interaction range", "m", 0.1, 50.0),
    "speed_deg_s": Limits("speed limit", "°/s", 1.0, 3600.0),
    "accel_deg_s2": Limits("acceleration limit", "°/s²", 1.0, 36000.0),
    "s_f": Limits("smoothing s_f", "", 0.0, 1.0),
    "max_turn_deg": Limits("largest turn", "°", 0.0, 360.0),
}


@dataclass(frozen=True)
class AppSettings:
    port: str = SIMULATED
    source: str = "synthetic"  # 'synthetic', a camera index or a video file
    range_m: float = 5.0  # visitors farther from the belt's axis are ignored
    speed_deg_s: float = 180.0
    accel_deg_s2: float = 720.0
    tracking: bool = False
    s_f: float = 0.15
    bands: bool = False  # robust over the identified intervals
    max_turn_deg: float = 0.0  # 0: no turn-robust design
    belt: str = ""  # the belt's TOML (flyingbelt.params) for the simulated move; "": the paper's
    trials: tuple[tuple[str, float, float], ...] = field(default=())

    def with_value(self, name: str, value) -> AppSettings:
        """A copy with ``name`` set to ``value``, checked (``FieldError`` if it cannot be)."""
        if name in APP_LIMITS:
            value = APP_LIMITS[name].check(name, value)
        elif name in ("tracking", "bands"):
            value = bool(value)
        elif name == "belt":
            value = str(value).strip()
            if value:
                from flyingbelt.params import load_belt

                try:
                    load_belt(value)
                except (OSError, ValueError, KeyError, TypeError) as e:
                    raise FieldError(name, f"belt file {value}: {e}") from None
        elif name in ("port", "source"):
            value = str(value).strip()
            if not value:
                raise FieldError(name, f"{name} must not be empty")
        elif name == "trials":
            value = tuple((str(m), float(c), float(s)) for m, c, s in value)
        else:
            raise FieldError(name, f"unknown setting {name!r}")
        return replace(self, **{name: value})


def default_folder() -> Path:
    """``$FLYINGBELT_APP_DIR``, else the user's config folder (``~/.config/flyingbelt``)."""
    env = os.environ.get("FLYINGBELT_APP_DIR")
    if env:
        return Path(env)
    import platformdirs

    return Path(platformdirs.user_config_dir("flyingbelt"))


def _set_aside(path: Path, why: str) -> str:
    kept = path.with_name(path.name + ".unreadable")
    os.replace(path, kept)
    return f"{path.name} could not be read ({why}); the defaults are shown and the file was " \
           f"kept as {kept.name}"


class SettingsStore:
    """The three files in one folder; each ``load_*`` returns (value, messages)."""

    def __init__(self, folder: str | Path | None = None) -> None:
        self.folder = Path(folder) if folder is not None else default_folder()
        self.folder.mkdir(parents=True, exist_ok=True)
        self.app_path = self.folder / "app.toml"
        self.vision_path = self.folder / "vision.toml"
        self.modes_path = self.folder / "modes.toml"

    # -- app.toml ---------------------------------------------------------------------
    def load_app(self) -> tuple[AppSettings, list[str]]:
        if not self.app_path.exists():
            return AppSettings(), []
        try:
            doc = tomllib.loads(self.app_path.read_text(encoding="utf-8"))
            s = AppSettings()
            known = {f.name for f in fields(AppSettings)} - {"trials"}
            for k, v in doc.get("app", {}).items():
                if k not in known:
                    raise FieldError(k, f"unknown setting {k!r}")
                s = s.with_value(k, v)
            trials = [(t["mode"], t["cycles"], t["seconds"]) for t in doc.get("trial", [])]
            return s.with_value("trials", trials), []
        except (tomllib.TOMLDecodeError, ValueError, KeyError, TypeError, UnicodeDecodeError) as e:
            return AppSettings(), [_set_aside(self.app_path, str(e))]

    def save_app(self, s: AppSettings) -> None:
        doc = {k: v for k, v in asdict(s).items() if k != "trials"}
        doc = {"app": doc, "trial": [{"mode": m, "cycles": c, "seconds": sec}
                                     for m, c, sec in s.trials]}
        text = "# flyingbelt installer app: this installation's settings (written by the app)\n"
        atomic_write_text(self.app_path, text + tomli_w.dumps(doc))

    # -- vision.toml ------------------------------------------------------------------
    def load_vision(self) -> tuple[VisionConfig, list[str]]:
        if not self.vision_path.exists():
            return load_config(None), []
        try:
            return load_config(self.vision_path), []
        except (ValueError, TypeError, UnicodeDecodeError) as e:
            return load_config(None), [_set_aside(self.vision_path, str(e))]

    def save_vision(self, cfg: VisionConfig) -> None:
        cam = cfg.camera
        camera = {"width": cam.width, "height": cam.height, "f_px": cam.f_px,
                  "height_m": cam.height_m, "center": [float(cam.cx), float(cam.cy)],
                  "home_deg": round(math.degrees(cam.home_rad), 6)}
        if cam.roi_px:
            camera["roi"] = [[float(u), float(v)] for u, v in cam.roi_px]
        doc = {"camera": camera,
               "policy": {"threshold_deg": cfg.threshold_deg, "idle_deg": cfg.idle_deg,
                          "idle_delay_s": cfg.idle_delay_s}}
        text = "# flyingbelt vision config (written by the installer app; " \
               "`flyingbelt track --config` reads it)\n"
        atomic_write_text(self.vision_path, text + tomli_w.dumps(doc))

    # -- modes.toml -------------------------------------------------------------------
    def load_modes(self) -> tuple[ModalSet | None, list[str]]:
        if not self.modes_path.exists():
            return None, []
        try:
            return ModalSet.load(self.modes_path), []
        except ValueError as e:
            return None, [_set_aside(self.modes_path, str(e))]

    def save_modes(self, modes: ModalSet) -> None:
        modes.save(self.modes_path)
