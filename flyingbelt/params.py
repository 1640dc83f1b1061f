"""Physical parameters of one belt: a frozen dataclass in SI units, loaded from TOML.

The defaults table is ``data/belts/paper.toml`` (the paper's Table "Model parameters");
another belt is another TOML file with the same keys.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flyingbelt.units import DEG

REPO_ROOT = Path(__file__).resolve().parents[1]
BELTS_DIR = REPO_ROOT / "data" / "belts"
PAPER_TOML = BELTS_DIR / "paper.toml"


@dataclass(frozen=True)
class BeltParams:
    """One belt and its suspension.

    Attributes
    ----------
    cable_lengths_m : (l^A, l^B, l^C) [m], the three filaments.
    r1_m : rotor anchor-arm radius [m]; anchors at 0°, 120°, 240° in the rotor frame.
    r2_m : belt radius [m]; cable attachments 120° apart on it.
    c2_m : distance of the belt's CoM from its centre O2 along x2 (towards the buckle) [m].
    kappa_rad : offset angle from cable attachment A to the x2 axis (buckle) [rad].
    m2_kg : belt mass [kg].
    J2_kgm2 : principal inertias (Jx, Jy, Jz) about the CoM in the x2, y2, z2 axes [kg m²].
    g_m_s2 : gravity [m/s²].
    name : a label for reports.
    """

    cable_lengths_m: tuple[float, float, float] = (1.5, 1.5, 1.5)
    r1_m: float = 0.32
    r2_m: float = 0.15
    c2_m: float = 0.015
    kappa_rad: float = 0.0
    m2_kg: float = 0.147
    J2_kgm2: tuple[float, float, float] = (0.0015, 0.0018, 0.0033)
    g_m_s2: float = 9.81
    name: str = "paper"

    def __post_init__(self) -> None:
        object.__setattr__(self, "cable_lengths_m", tuple(float(x) for x in self.cable_lengths_m))
        object.__setattr__(self, "J2_kgm2", tuple(float(x) for x in self.J2_kgm2))
        validate(self)

    # -- derived quantities -------------------------------------------------------------
    @property
    def drop_m(self) -> float:
        """Vertical drop of a cable when cables hang in radial planes [m] (mean cable)."""
        length = float(np.mean(self.cable_lengths_m))
        return math.sqrt(length**2 - (self.r1_m - self.r2_m) ** 2)

    def vector(self) -> np.ndarray:
        """The numeric parameter vector in the order of ``model.symbolic.PARAM_NAMES``."""
        return np.array(
            [*self.cable_lengths_m, self.r1_m, self.r2_m, self.c2_m, self.kappa_rad,
             self.m2_kg, *self.J2_kgm2, self.g_m_s2],
            dtype=float,
        )

    def replace(self, **changes) -> BeltParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    # -- files ----------------------------------------------------------------------------
    @classmethod
    def from_toml(cls, path: str | Path) -> BeltParams:
        """Load a belt from a TOML file (schema: ``data/belts/paper.toml``)."""
        path = Path(path)
        try:
            with path.open("rb") as f:
                doc = tomllib.load(f)
        except FileNotFoundError:
            raise FileNotFoundError(f"belt file not found: {path}") from None
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"belt file {path} is not valid TOML: {e}") from None
        return cls.from_dict(doc, source=str(path))

    @classmethod
    def from_dict(cls, doc: dict, source: str = "<dict>") -> BeltParams:
        """Build from the TOML document's nested dict; unknown or missing keys are errors."""
        known = {
            "geometry": {"cable_lengths_m", "r1_m", "r2_m", "c2_m", "kappa_deg"},
            "inertia": {"m2_kg", "J2_kgm2"},
            "environment": {"g_m_s2"},
        }
        extra = set(doc) - set(known) - {"name"}
        if extra:
            raise ValueError(f"{source}: unknown section(s) {sorted(extra)}")
        flat: dict = {}
        for section, keys in known.items():
            table = doc.get(section)
            if not isinstance(table, dict):
                raise ValueError(f"{source}: missing section [{section}]")
            unknown = set(table) - keys
            missing = keys - set(table)
            if unknown:
                raise ValueError(f"{source}: unknown key(s) {sorted(unknown)} in [{section}]")
            if missing:
                raise ValueError(f"{source}: missing key(s) {sorted(missing)} in [{section}]")
            flat.update(table)
        cables = flat["cable_lengths_m"]
        if not (isinstance(cables, list) and len(cables) == 3):
            raise ValueError(
                f"{source}: cable_lengths_m must be a list of 3 lengths, got {cables!r}")
        inertia = flat["J2_kgm2"]
        if not (isinstance(inertia, list) and len(inertia) == 3):
            raise ValueError(f"{source}: J2_kgm2 must be a list of 3 inertias, got {inertia!r}")
        return cls(
            cable_lengths_m=tuple(cables), r1_m=flat["r1_m"], r2_m=flat["r2_m"],
            c2_m=flat["c2_m"], kappa_rad=flat["kappa_deg"] * DEG, m2_kg=flat["m2_kg"],
            J2_kgm2=tuple(inertia), g_m_s2=flat["g_m_s2"], name=str(doc.get("name", source)),
        )

    def to_toml(self) -> str:
        """The TOML text that ``from_toml`` reads back to an equal object."""
        def flist(xs):
            return "[" + ", ".join(repr(float(x)) for x in xs) + "]"
        return (
            f'name = "{self.name}"\n\n[geometry]\n'
            f"cable_lengths_m = {flist(self.cable_lengths_m)}\n"
            f"r1_m = {self.r1_m!r}\nr2_m = {self.r2_m!r}\nc2_m = {self.c2_m!r}\n"
            f"kappa_deg = {self.kappa_rad / DEG!r}\n\n[inertia]\n"
            f"m2_kg = {self.m2_kg!r}\nJ2_kgm2 = {flist(self.J2_kgm2)}\n\n"
            f"[environment]\ng_m_s2 = {self.g_m_s2!r}\n"
        )


def validate(p: BeltParams) -> None:
    """Raise ``ValueError`` naming the quantity, its value and the limit it breaks."""
    scalars = {"r1_m": p.r1_m, "r2_m": p.r2_m, "c2_m": p.c2_m, "kappa_rad": p.kappa_rad,
               "m2_kg": p.m2_kg, "g_m_s2": p.g_m_s2}
    for name, value in scalars.items():
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
    for name, values in (("cable_lengths_m", p.cable_lengths_m), ("J2_kgm2", p.J2_kgm2)):
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{name} must be finite, got {values}")
    for name in ("r1_m", "r2_m", "m2_kg", "g_m_s2"):
        if scalars[name] <= 0:
            raise ValueError(f"{name} must be > 0, got {scalars[name]}")
    if p.c2_m < 0:
        raise ValueError(f"c2_m must be >= 0 (the CoM lies towards the buckle), got {p.c2_m}")
    if p.c2_m >= p.r2_m:
        raise ValueError(f"c2_m must be < r2_m = {p.r2_m}, got {p.c2_m}")
    gap = abs(p.r1_m - p.r2_m)
    for k, length in zip("ABC", p.cable_lengths_m, strict=True):
        if length <= gap:
            raise ValueError(
                f"cable length l^{k} must be > |r1 - r2| = {gap:g} m, got {length:g} m")
    jx, jy, jz = p.J2_kgm2
    if min(p.J2_kgm2) <= 0:
        raise ValueError(f"J2_kgm2 must be positive definite (all > 0), got {p.J2_kgm2}")
    for a, b, c, label in ((jx, jy, jz, "Jx + Jy >= Jz"), (jy, jz, jx, "Jy + Jz >= Jx"),
                           (jz, jx, jy, "Jz + Jx >= Jy")):
        if a + b < c * (1 - 1e-12):
            raise ValueError(f"J2_kgm2 = {p.J2_kgm2} violates the triangle inequality {label}")


def load_belt(path: str | Path | None = None) -> BeltParams:
    """The belt in ``path``, or the paper's belt when ``path`` is None."""
    return BeltParams.from_toml(PAPER_TOML if path is None else path)
