"""``installation.toml``: the belts on the floor, the cameras over it, the broker.

Floor frame: x, y [m] on the floor, angles counter-clockwise from +x seen from above. Degrees
at this edge only. Passwords never live in this file: ``[broker] secrets`` names a TOML file
(``[users] name = "password"``, mode 0600) written by ``flyingbelt fleet broker``; a relative
path is relative to the installation file.
"""

from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from flyingbelt.fleet.topics import ROOT, check_belt_id
from flyingbelt.params import REPO_ROOT
from flyingbelt.vision.geometry import FisheyeCamera

DEFAULT_FILE = REPO_ROOT / "data" / "installation.toml"


@dataclass(frozen=True)
class Belt:
    id: str
    x_m: float
    y_m: float
    home_rad: float        # the belt's home (0°) direction in the floor frame
    idle_rad: float = 0.0  # the angle it returns to with nobody around (from home)
    port: str = "virtual"  # the board's serial port on its agent's computer
    user: str = ""         # broker user of its agent (default belt-<id>)

    def __post_init__(self) -> None:
        check_belt_id(self.id)
        if not self.user:
            object.__setattr__(self, "user", f"belt-{self.id}")

    def angle_to(self, x_m: float, y_m: float) -> float:
        """The belt angle [rad] (from home, counter-clockwise) that faces floor point (x, y)."""
        a = math.atan2(y_m - self.y_m, x_m - self.x_m) - self.home_rad
        return math.atan2(math.sin(a), math.cos(a))


@dataclass(frozen=True)
class Camera:
    id: str
    model: FisheyeCamera   # its own image geometry; home_rad 0: the image's +x is the yaw
    x_m: float             # the floor point under the lens
    y_m: float
    yaw_rad: float         # direction of the image's +x axis in the floor frame
    range_m: float = 3.0   # detections further from the nadir are not used

    def to_floor(self, u: float, v: float) -> tuple[float, float] | None:
        """Pixel → floor (x, y) [m], or None beyond ``range_m``."""
        angle, dist = self.model.to_floor(u, v)
        if dist > self.range_m:
            return None
        a = angle + self.yaw_rad
        return self.x_m + dist * math.cos(a), self.y_m + dist * math.sin(a)

    def to_local(self, x_m: float, y_m: float) -> tuple[float, float]:
        """Floor (x, y) → the camera's own floor frame (x along the image's +x)."""
        dx, dy = x_m - self.x_m, y_m - self.y_m
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return c * dx + s * dy, -s * dx + c * dy


@dataclass(frozen=True)
class Broker:
    host: str = "127.0.0.1"
    port: int = 1883
    tls: bool = False
    cafile: str = ""
    secrets: str = ""
    root: str = ROOT

    @property
    def url(self) -> str:
        return f"{'mqtts' if self.tls else 'mqtt'}://{self.host}:{self.port}"


@dataclass(frozen=True)
class Installation:
    belts: tuple[Belt, ...]
    cameras: tuple[Camera, ...]
    broker: Broker = field(default_factory=Broker)
    silence_s: float = 2.0   # no target this long → the board returns to its idle angle
    rate_hz: float = 100.0
    path: Path | None = None

    def belt(self, belt_id: str) -> Belt:
        for b in self.belts:
            if b.id == belt_id:
                return b
        raise ValueError(f"belt {belt_id!r} is not in the installation "
                         f"(belts: {', '.join(b.id for b in self.belts)})")

    def select(self, spec: str) -> list[Belt]:
        """``all`` or comma-separated ids."""
        if spec == "all":
            return list(self.belts)
        return [self.belt(s.strip()) for s in spec.split(",") if s.strip()]

    def secrets_path(self) -> Path:
        p = Path(os.environ.get("FLYINGBELT_SECRETS") or self.broker.secrets
                 or REPO_ROOT / "out" / "fleet" / "secrets.toml")
        if not p.is_absolute() and self.path is not None:
            p = self.path.parent / p
        return p.resolve()

    def password(self, user: str) -> str:
        return load_secrets(self.secrets_path())[user]


def load_secrets(path: Path) -> dict[str, str]:
    try:
        doc = tomllib.loads(Path(path).read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"broker secrets not found: {path} (`flyingbelt fleet broker` "
                                "writes them)") from None
    users = doc.get("users", {})
    if not isinstance(users, dict) or not all(isinstance(v, str) for v in users.values()):
        raise ValueError(f"{path}: [users] must map user names to password strings")
    return users


def _num(doc: dict, key: str, where: str, default=None, lo=-math.inf, hi=math.inf) -> float:
    v = doc.get(key, default)
    if v is None:
        raise ValueError(f"{where}: {key} is missing")
    if isinstance(v, bool) or not isinstance(v, int | float) or not (lo <= v <= hi):
        raise ValueError(f"{where}: {key} must be a number in [{lo}, {hi}], got {v!r}")
    return float(v)


def _unknown(doc: dict, allowed: set[str], where: str) -> None:
    extra = set(doc) - allowed
    if extra:
        raise ValueError(f"{where}: unknown key(s) {sorted(extra)}")


def _belt(d: dict, where: str) -> Belt:
    _unknown(d, {"id", "x_m", "y_m", "home_deg", "idle_deg", "port", "user"}, where)
    bid = check_belt_id(str(d.get("id", "")))
    return Belt(bid, _num(d, "x_m", where), _num(d, "y_m", where),
                math.radians(_num(d, "home_deg", where, 0.0, -360, 360)),
                math.radians(_num(d, "idle_deg", where, 0.0, -360, 360)),
                str(d.get("port", "virtual")), str(d.get("user", f"belt-{bid}")))


def _camera(d: dict, where: str) -> Camera:
    _unknown(d, {"id", "x_m", "y_m", "yaw_deg", "height_m", "f_px", "width", "height",
                 "range_m"}, where)
    model = FisheyeCamera(width=int(_num(d, "width", where, 640, 16, 8192)),
                          height=int(_num(d, "height", where, 480, 16, 8192)),
                          f_px=_num(d, "f_px", where, 150.0, 1e-3),
                          height_m=_num(d, "height_m", where, 2.5, 1e-3))
    return Camera(str(d.get("id", "")), model, _num(d, "x_m", where), _num(d, "y_m", where),
                  math.radians(_num(d, "yaw_deg", where, 0.0, -360, 360)),
                  _num(d, "range_m", where, 3.0, 1e-3))


def load_installation(path: str | Path | None = None) -> Installation:
    path = Path(path or DEFAULT_FILE)
    try:
        doc = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise FileNotFoundError(f"installation file not found: {path}") from None
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"installation file {path} is not valid TOML: {e}") from None
    _unknown(doc, {"broker", "fleet", "belt", "camera"}, str(path))
    b = doc.get("broker", {})
    _unknown(b, {"host", "port", "tls", "cafile", "secrets", "root"}, f"{path} [broker]")
    broker = Broker(str(b.get("host", "127.0.0.1")),
                    int(_num(b, "port", f"{path} [broker]", 1883, 1, 65535)),
                    bool(b.get("tls", False)), str(b.get("cafile", "")),
                    str(b.get("secrets", "")), str(b.get("root", ROOT)))
    f = doc.get("fleet", {})
    _unknown(f, {"silence_s", "rate_hz"}, f"{path} [fleet]")
    belts = tuple(_belt(d, f"{path} belt #{k + 1}") for k, d in enumerate(doc.get("belt", [])))
    cams = tuple(_camera(d, f"{path} camera #{k + 1}")
                 for k, d in enumerate(doc.get("camera", [])))
    if not belts:
        raise ValueError(f"{path}: no [[belt]] listed")
    for kind, items in (("belt", belts), ("camera", cams)):
        ids = [i.id for i in items]
        if len(set(ids)) != len(ids):
            raise ValueError(f"{path}: duplicate {kind} id in {ids}")
    return Installation(belts, cams, broker,
                        _num(f, "silence_s", f"{path} [fleet]", 2.0, 0.05, 86400),
                        _num(f, "rate_hz", f"{path} [fleet]", 100.0, 0.1, 100), path)
