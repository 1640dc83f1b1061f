"""Modes of vibration: the seam between the physics (model, identification) and the shaper.

A ``Mode`` is a natural frequency ``omega`` [rad/s], a damping ratio ``xi`` [-], a name and an
optional uncertainty band of ``omega`` [rad/s]. A ``ModalSet`` is an ordered set of them.
"""

from __future__ import annotations

import itertools
import math
import tomllib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from flyingbelt.io import atomic_write_text


@dataclass(frozen=True)
class Mode:
    """One mode: ``omega`` [rad/s] > 0, ``xi`` in [0, 1), ``band`` = (lo, hi) [rad/s] or None.

    ``order`` is the robustness order the shaper gives it: 0 = ZV (V = 0), 1 = ZVD (and the
    first derivatives), 2 = ZVDD (and the second derivatives).
    """

    omega: float
    xi: float = 0.0
    name: str = ""
    band: tuple[float, float] | None = None
    order: int = 1

    def __post_init__(self) -> None:
        if not (isinstance(self.omega, (int, float)) and math.isfinite(self.omega)) \
                or self.omega <= 0:
            raise ValueError(f"omega must be a finite number > 0 rad/s, got {self.omega!r}")
        if not (isinstance(self.xi, (int, float)) and math.isfinite(self.xi)) \
                or not 0 <= self.xi < 1:
            raise ValueError(f"xi must be in [0, 1), got {self.xi!r}")
        if self.order not in (0, 1, 2):
            raise ValueError(f"order must be 0 (ZV), 1 (ZVD) or 2 (ZVDD), got {self.order!r}")
        if self.band is not None:
            lo, hi = (float(b) for b in self.band)
            if not (0 < lo <= self.omega <= hi and math.isfinite(hi)):
                raise ValueError(
                    f"band of mode {self.name or self.omega} must satisfy 0 < lo <= omega <= hi, "
                    f"got ({lo}, {hi}) around omega = {self.omega}")
            object.__setattr__(self, "band", (lo, hi))
        object.__setattr__(self, "omega", float(self.omega))
        object.__setattr__(self, "xi", float(self.xi))

    @property
    def f_hz(self) -> float:
        """Natural frequency [Hz]."""
        return self.omega / (2 * math.pi)

    @property
    def period_s(self) -> float:
        """Undamped period [s]."""
        return 2 * math.pi / self.omega


@dataclass(frozen=True)
class ModalSet:
    """An ordered set of distinct modes (sorted by omega)."""

    modes: tuple[Mode, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        modes = tuple(sorted(self.modes, key=lambda m: m.omega))
        if not modes:
            raise ValueError("a ModalSet needs at least one mode")
        for a, b in itertools.pairwise(modes):
            if abs(a.omega - b.omega) <= 1e-9 * b.omega and abs(a.xi - b.xi) <= 1e-12:
                raise ValueError(f"duplicate modes: omega = {a.omega} rad/s, xi = {a.xi} twice")
        object.__setattr__(self, "modes", modes)

    @classmethod
    def from_arrays(cls, omega: Iterable[float], xi: Iterable[float] | float = 0.0,
                    names: Iterable[str] | None = None, order: int = 1) -> ModalSet:
        """Modes from parallel lists (``xi`` may be one number for all)."""
        omega = list(omega)
        xis = [xi] * len(omega) if isinstance(xi, (int, float)) else list(xi)
        if len(xis) != len(omega):
            raise ValueError(f"got {len(omega)} omega values but {len(xis)} xi values")
        names = list(names) if names is not None else [f"mode {i + 1}" for i in range(len(omega))]
        return cls(tuple(Mode(w, z, n, order=order)
                         for w, z, n in zip(omega, xis, names, strict=True)))

    def __iter__(self) -> Iterator[Mode]:
        return iter(self.modes)

    def __len__(self) -> int:
        return len(self.modes)

    def __getitem__(self, i: int) -> Mode:
        return self.modes[i]

    @property
    def omega(self) -> list[float]:
        return [m.omega for m in self.modes]

    @property
    def xi(self) -> list[float]:
        return [m.xi for m in self.modes]

    def with_order(self, order: int) -> ModalSet:
        """The same modes, all at robustness ``order``."""
        return ModalSet(tuple(Mode(m.omega, m.xi, m.name, m.band, order) for m in self.modes))

    def scaled(self, factor: float) -> ModalSet:
        """The same modes with every frequency × ``factor`` (a belt whose true frequencies are
        off its design's)."""
        if not (math.isfinite(factor) and factor > 0):
            raise ValueError(f"the frequency factor must be finite and > 0, got {factor!r}")
        return ModalSet(tuple(Mode(m.omega * factor, m.xi, m.name, m.band, m.order)
                              for m in self.modes))

    # -- modes files (TOML) ------------------------------------------------------------
    def to_toml(self) -> str:
        lines = ["# flyingbelt modes file: omega [rad/s], xi [-], optional band [rad/s]"]
        for m in self.modes:
            lines += ["", "[[mode]]", f'name = "{m.name}"', f"omega_rad_s = {m.omega!r}",
                      f"xi = {m.xi!r}", f"order = {m.order}"]
            if m.band is not None:
                lines.append(f"band_rad_s = [{m.band[0]!r}, {m.band[1]!r}]")
        return "\n".join(lines) + "\n"

    def save(self, path: str | Path) -> None:
        atomic_write_text(Path(path), self.to_toml())

    @classmethod
    def load(cls, path: str | Path) -> ModalSet:
        """Read a modes file written by ``save`` (or by ``flyingbelt identify -o``)."""
        path = Path(path)
        try:
            doc = tomllib.loads(path.read_text())
        except (OSError, UnicodeDecodeError) as e:
            raise ValueError(f"cannot read modes file {path}: {e}") from None
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"modes file {path} is not valid TOML: {e}") from None
        entries = doc.get("mode")
        if not isinstance(entries, list) or not entries:
            raise ValueError(f"modes file {path} has no [[mode]] entries")
        modes = []
        for i, e in enumerate(entries):
            where = f"modes file {path}: mode {i + 1}"
            if "omega_rad_s" not in e:
                raise ValueError(f"{where} has no omega_rad_s")
            xi = e.get("xi", 0.0)
            band = e.get("band_rad_s")
            order = e.get("order", 1)
            if isinstance(order, bool) or not isinstance(order, int):
                raise ValueError(f"{where}: order = {order!r} must be 0 (ZV), 1 (ZVD) or "
                                 "2 (ZVDD)")
            try:
                modes.append(Mode(e["omega_rad_s"], 0.0 if xi is None else xi,
                                  e.get("name", f"mode {i + 1}"),
                                  tuple(band) if band is not None else None, order))
            except (ValueError, TypeError) as err:
                raise ValueError(f"{where}: {err}") from None
        return cls(tuple(modes))
