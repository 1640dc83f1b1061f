"""Coefficient files: the paper's XML (read back with defusedxml and validated) and the C header
of the firmware's built-in default shaper.

Schema, version 1 (``flyingbelt-shaper``)::

    <flyingbelt-shaper version="1">
      <sampling ts_s="0.01"/>
      <design kind="h2" s_f="0.15" n_min="412"/>
      <modes>
        <mode name="swing" omega_rad_s="2.58" xi="0.01" order="1"/> ...
      </modes>
      <taps n="474" crc32="1a2b3c4d">0.000123 0.000456 ...</taps>
    </flyingbelt-shaper>

Taps are float32 values printed with 9 significant digits (exact round trip); ``crc32`` is the
CRC-32 (zlib, IEEE 802.3) of their float32 little-endian bytes — what the firmware stores and
reports — as 8 hex digits.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
from defusedxml import DefusedXmlException
from defusedxml import ElementTree as SafeET

from flyingbelt.io import atomic_write_text
from flyingbelt.modes import ModalSet, Mode
from flyingbelt.shaping.shaper import Shaper

SCHEMA_VERSION = 1
#: The firmware's FIR length limit [taps] (firmware/core config).
FIRMWARE_MAX_TAPS = 4096
SUM_TOL = 1e-6
#: Bytes a coefficient file may take per tap, and for everything else: a larger file is
#: refused before it is read (a valid file of 4096 taps is ~70 kB).
FILE_BYTES_PER_TAP = 40
FILE_BYTES_OVERHEAD = 65536


def max_file_bytes(max_taps: int = FIRMWARE_MAX_TAPS) -> int:
    return FILE_BYTES_OVERHEAD + FILE_BYTES_PER_TAP * max_taps


class CoefficientFileError(ValueError):
    """An unreadable, invalid or tampered coefficient file."""


def taps_float32(taps: np.ndarray) -> np.ndarray:
    return np.asarray(taps, dtype="<f4")


def crc32_of_taps(taps: np.ndarray) -> int:
    """CRC-32 of the taps as float32 little-endian bytes."""
    return zlib.crc32(taps_float32(taps).tobytes()) & 0xFFFFFFFF


def to_xml(shaper: Shaper) -> str:
    root = shaper_element(shaper)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def shaper_element(shaper: Shaper) -> ET.Element:
    """The ``<flyingbelt-shaper>`` element of one shaper (a file's root, or a strategy's
    class)."""
    root = ET.Element("flyingbelt-shaper", version=str(SCHEMA_VERSION))
    ET.SubElement(root, "sampling", ts_s=repr(float(shaper.ts_s)))
    d = {"kind": shaper.kind}
    if shaper.s_f is not None:
        d["s_f"] = repr(float(shaper.s_f))
    if shaper.n_min is not None:
        d["n_min"] = str(int(shaper.n_min))
    ET.SubElement(root, "design", d)
    modes = ET.SubElement(root, "modes")
    for m in shaper.modes or ():
        ET.SubElement(modes, "mode", name=m.name, omega_rad_s=repr(m.omega), xi=repr(m.xi),
                      order=str(m.order))
    t32 = taps_float32(shaper.taps)
    taps = ET.SubElement(root, "taps", n=str(t32.size), crc32=f"{crc32_of_taps(t32):08x}")
    taps.text = " ".join(f"{v:.9g}" for v in t32)
    return root


def save_xml(shaper: Shaper, path: str | Path) -> Path:
    """Write atomically: a reader sees the old file or the new one, never half of one."""
    path = Path(path)
    atomic_write_text(path, to_xml(shaper))
    return path


def _attr(el, name: str, path) -> str:
    value = el.get(name)
    if value is None:
        raise CoefficientFileError(f"{path}: <{el.tag}> has no attribute {name!r}")
    return value


def _float(el, name: str, path) -> float:
    text = _attr(el, name, path)
    try:
        value = float(text)
    except ValueError:
        raise CoefficientFileError(f"{path}: {name} = {text!r} is not a number") from None
    if not math.isfinite(value):
        raise CoefficientFileError(f"{path}: {name} must be finite, got {text}")
    return value


def _int(el, name: str, path, default: int | None = None) -> int:
    text = el.get(name)
    if text is None:
        if default is None:
            raise CoefficientFileError(f"{path}: <{el.tag}> has no attribute {name!r}")
        return default
    if not text.strip().isdigit():
        raise CoefficientFileError(f"{path}: <{el.tag}> {name} = {text!r} is not a whole "
                                   "number")
    return int(text)


def _modes(modes_el, path) -> ModalSet:
    modes = []
    for i, m in enumerate(modes_el):
        order = _int(m, "order", path, default=1)
        try:
            modes.append(Mode(_float(m, "omega_rad_s", path), _float(m, "xi", path),
                              m.get("name", ""), order=order))
        except ValueError as e:
            if isinstance(e, CoefficientFileError):
                raise
            raise CoefficientFileError(f"{path}: mode {i + 1}: {e}") from None
    try:
        return ModalSet(tuple(modes))
    except ValueError as e:
        raise CoefficientFileError(f"{path}: {e}") from None


def parse_xml(text: str, path: str = "<xml>", max_taps: int = FIRMWARE_MAX_TAPS):
    """The root element of a coefficient file, parsed safely (size bound, no entities)."""
    if len(text) > max_file_bytes(max_taps):
        raise CoefficientFileError(
            f"{path}: {len(text)} characters is more than a coefficient file of at most "
            f"{max_taps} taps can hold ({max_file_bytes(max_taps)}); refused unparsed")
    try:
        root = SafeET.fromstring(text)
    except DefusedXmlException as e:  # entities, DTDs: the classic XML bombs
        raise CoefficientFileError(f"{path}: refused: {type(e).__name__}: {e}") from None
    except (SafeET.ParseError, ValueError) as e:
        raise CoefficientFileError(f"{path}: not well-formed XML ({e})") from None
    return root


def from_xml(text: str, path: str = "<xml>", max_taps: int = FIRMWARE_MAX_TAPS) -> Shaper:
    """Parse and validate; every problem raises ``CoefficientFileError`` naming it."""
    return shaper_from_element(parse_xml(text, path, max_taps), path, max_taps)


def shaper_from_element(root, path: str = "<xml>", max_taps: int = FIRMWARE_MAX_TAPS) -> Shaper:
    """One ``<flyingbelt-shaper>`` element, validated (see ``from_xml``)."""
    if root.tag != "flyingbelt-shaper":
        raise CoefficientFileError(f"{path}: root element is <{root.tag}>, "
                                   "expected <flyingbelt-shaper>")
    version = _attr(root, "version", path)
    if version != str(SCHEMA_VERSION):
        raise CoefficientFileError(f"{path}: schema version {version} is not supported "
                                   f"(this reader knows version {SCHEMA_VERSION})")
    sampling, design, modes_el, taps_el = (root.find(t) for t in
                                           ("sampling", "design", "modes", "taps"))
    for tag, el in (("sampling", sampling), ("taps", taps_el)):
        if el is None:
            raise CoefficientFileError(f"{path}: missing <{tag}>")
    ts = _float(sampling, "ts_s", path)
    if ts <= 0:
        raise CoefficientFileError(f"{path}: ts_s must be > 0, got {ts}")
    n_attr = _int(taps_el, "n", path)
    if n_attr > max_taps:
        raise CoefficientFileError(
            f"{path}: n = {n_attr} taps exceeds the firmware's limit of {max_taps}")
    words = (taps_el.text or "").split()
    if len(words) != n_attr:
        raise CoefficientFileError(f"{path}: n = {n_attr} but {len(words)} taps are listed")
    try:
        taps = np.array([float(w) for w in words], dtype=np.float64)
    except ValueError:
        raise CoefficientFileError(f"{path}: taps contain a non-number") from None
    if taps.size == 0:
        raise CoefficientFileError(f"{path}: no taps")
    if not np.all(np.isfinite(taps)):
        raise CoefficientFileError(f"{path}: taps must be finite (found NaN or inf)")
    if np.min(taps) < 0:
        raise CoefficientFileError(f"{path}: taps must be >= 0, found {np.min(taps):.3g} "
                                   f"at index {int(np.argmin(taps))}")
    total = float(np.sum(taps))
    if abs(total - 1.0) > SUM_TOL:
        raise CoefficientFileError(f"{path}: taps sum to {total:.9g}, not 1 within {SUM_TOL}")
    crc_text = _attr(taps_el, "crc32", path)
    crc = crc32_of_taps(taps)
    if crc_text.lower() != f"{crc:08x}":
        raise CoefficientFileError(f"{path}: CRC-32 mismatch: the file says {crc_text}, the "
                                   f"taps give {crc:08x} (edited or corrupted)")
    modes = _modes(modes_el, path) if modes_el is not None and len(modes_el) else None
    kind, s_f, n_min = "file", None, None
    if design is not None:
        kind = design.get("kind", "file")
        s_f = _float(design, "s_f", path) if design.get("s_f") is not None else None
        n_min = _int(design, "n_min", path) if design.get("n_min") is not None else None
    return Shaper(taps, ts, modes, kind, s_f, n_min, meta={"crc32": crc, "path": str(path)})


def load_xml(path: str | Path, max_taps: int = FIRMWARE_MAX_TAPS) -> Shaper:
    path = Path(path)
    return from_xml(read_text_bounded(path, max_taps), str(path), max_taps)


def read_text_bounded(path: Path, max_taps: int = FIRMWARE_MAX_TAPS) -> str:
    """A coefficient file's text; one too large for ``max_taps`` taps is refused unread."""
    try:
        size = path.stat().st_size
        if size > max_file_bytes(max_taps):
            raise CoefficientFileError(
                f"{path}: {size / 1e6:.3g} MB is larger than a coefficient file of at most "
                f"{max_taps} taps can be ({max_file_bytes(max_taps) / 1e6:.2g} MB); refused "
                "unread")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise CoefficientFileError(f"cannot read coefficient file {path}: {e}") from None
    return text


def to_c_header(shaper: Shaper, name: str = "DEFAULT_SHAPER") -> str:
    """The firmware's built-in default: float32 taps, their count, Ts and CRC-32."""
    t32 = taps_float32(shaper.taps)
    modes = ", ".join(f"{m.name} {m.omega:g} rad/s xi {m.xi:g}" for m in shaper.modes or ())
    lines = [
        "// Generated by `flyingbelt header` (flyingbelt.shaping.coeffs.to_c_header).",
        "// Do not edit: tests/test_coefficient_files.py fails if this differs from the generator.",
        f"// {shaper.kind} shaper, s_f = {shaper.s_f}, n_min = {shaper.n_min}; modes: {modes}",
        "#pragma once", "#include <stdint.h>", "",
        f"#define {name}_TAPS {t32.size}u",
        f"#define {name}_TS_US {round(shaper.ts_s * 1e6)}u",
        f"#define {name}_CRC32 0x{crc32_of_taps(t32):08x}u", "",
        f"static const float {name.lower()}_taps[{name}_TAPS] = {{",
    ]
    for i in range(0, t32.size, 6):
        lines.append("    " + " ".join(f"{v:.9g}f," for v in t32[i:i + 6]))
    lines += ["};", ""]
    return "\n".join(lines)
