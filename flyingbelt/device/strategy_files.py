"""Strategy coefficient files and the firmware's built-in default strategy header.

A move-aware strategy (``flyingbelt.moves.MoveStrategy``: K shapers and the K − 1 move sizes
between them) is stored as::

    <flyingbelt-strategy version="1" name="move_aware_direct">
      <edges rad="1.0471975511965976"/>
      <flyingbelt-shaper version="1"> ... </flyingbelt-shaper>     (class 0: the smallest moves)
      <flyingbelt-shaper version="1"> ... </flyingbelt-shaper>     (class 1)
    </flyingbelt-strategy>

each class a whole shaper element, validated as a shaper file is (CRC-32, Σh = 1, ...). A
strategy of one class is written as a plain shaper file, which every board and every reader
of the earlier format takes; ``load_coefficients`` reads both as a ``MoveStrategy``.

On the board the edges are whole steps of the stage (``edges_steps``): the firmware's router
compares each target increment's size [steps] with them.
"""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from pathlib import Path

from flyingbelt.io import atomic_write_text
from flyingbelt.moves.strategy import MoveStrategy, single
from flyingbelt.planning import STEPS_PER_REV
from flyingbelt.shaping.coeffs import (
    FIRMWARE_MAX_TAPS,
    CoefficientFileError,
    crc32_of_taps,
    parse_xml,
    read_text_bounded,
    shaper_element,
    shaper_from_element,
    taps_float32,
    to_xml,
)

STRATEGY_VERSION = 1
#: Classes the firmware's router runs at most (firmware/core/router.h: kMaxClasses).
FIRMWARE_MAX_CLASSES = 3
#: The largest edge the firmware accepts [steps] (100 turns).
FIRMWARE_MAX_EDGE_STEPS = 1_000_000


def edges_steps(strategy: MoveStrategy, steps_per_rev: int = STEPS_PER_REV) -> list[int]:
    """The strategy's edges as the board's whole steps (nearest)."""
    return [round(e / (2 * math.pi) * steps_per_rev) for e in strategy.edges_rad]


def strategy_to_xml(strategy: MoveStrategy) -> str:
    """A strategy's file text (one class: a plain shaper file)."""
    if len(strategy.shapers) == 1:
        return to_xml(strategy.shapers[0])
    root = ET.Element("flyingbelt-strategy", version=str(STRATEGY_VERSION), name=strategy.name)
    ET.SubElement(root, "edges", rad=" ".join(repr(float(e)) for e in strategy.edges_rad))
    for s in strategy.shapers:
        root.append(shaper_element(s))
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def save_strategy(strategy: MoveStrategy, path: str | Path) -> Path:
    """Write atomically: a reader sees the old file or the new one."""
    path = Path(path)
    atomic_write_text(path, strategy_to_xml(strategy))
    return path


def _edges(root, path: str) -> tuple[float, ...]:
    el = root.find("edges")
    if el is None or el.get("rad") is None:
        raise CoefficientFileError(f"{path}: missing <edges rad=...>")
    try:
        edges = tuple(float(w) for w in el.get("rad").split())
    except ValueError:
        raise CoefficientFileError(f"{path}: edges {el.get('rad')!r} are not numbers") from None
    return edges


def strategy_from_xml(text: str, path: str = "<xml>",
                      max_taps: int = FIRMWARE_MAX_TAPS) -> MoveStrategy:
    """A strategy or a plain shaper file, validated; every problem names itself."""
    root = parse_xml(text, path, max_taps)
    if root.tag == "flyingbelt-shaper":
        shaper = shaper_from_element(root, path, max_taps)
        return single(shaper)
    if root.tag != "flyingbelt-strategy":
        raise CoefficientFileError(f"{path}: root element is <{root.tag}>, expected "
                                   "<flyingbelt-strategy> or <flyingbelt-shaper>")
    if root.get("version") != str(STRATEGY_VERSION):
        raise CoefficientFileError(f"{path}: strategy version {root.get('version')} is not "
                                   f"supported (this reader knows version {STRATEGY_VERSION})")
    classes = root.findall("flyingbelt-shaper")
    if not classes:
        raise CoefficientFileError(f"{path}: a strategy needs at least one shaper")
    shapers = tuple(shaper_from_element(el, f"{path}: class {k + 1}", max_taps)
                    for k, el in enumerate(classes))
    total = sum(s.n for s in shapers)
    if total > max_taps:
        raise CoefficientFileError(f"{path}: the classes hold {total} taps in all, more than "
                                   f"the firmware's limit of {max_taps}")
    try:
        return MoveStrategy(shapers, _edges(root, path), root.get("name") or "strategy")
    except ValueError as e:
        raise CoefficientFileError(f"{path}: {e}") from None


def load_coefficients(path: str | Path, max_taps: int = FIRMWARE_MAX_TAPS) -> MoveStrategy:
    """Any coefficient file (a strategy, or one shaper as K = 1)."""
    path = Path(path)
    return strategy_from_xml(read_text_bounded(path, max_taps), str(path), max_taps)


def strategy_problems(strategy: MoveStrategy, max_classes: int = FIRMWARE_MAX_CLASSES,
                      steps_per_rev: int = STEPS_PER_REV) -> list[str]:
    """What keeps a strategy's layout off the firmware's router ([] if it fits)."""
    problems = []
    k = len(strategy.shapers)
    if k > max_classes:
        problems.append(f"it has {k} classes; the board's router runs at most {max_classes}")
    total = strategy.taps_per_tick
    if total > FIRMWARE_MAX_TAPS:
        problems.append(f"its classes hold {total} taps in all, more than the board's "
                        f"{FIRMWARE_MAX_TAPS}")
    e = edges_steps(strategy, steps_per_rev)
    if any(a <= 0 or a > FIRMWARE_MAX_EDGE_STEPS for a in e) or any(
            b <= a for a, b in itertools.pairwise(e)):
        problems.append(f"its edges in whole steps {e} are not increasing within "
                        f"1..{FIRMWARE_MAX_EDGE_STEPS}")
    return problems


def _c_float(v: float) -> str:
    """A C float literal's digits (9 significant: exact for float32); "0" becomes "0.0"."""
    text = f"{v:.9g}"
    return text if any(c in text for c in ".e") else text + ".0"


def strategy_c_header(strategy: MoveStrategy, name: str = "DEFAULT_STRATEGY",
                      steps_per_rev: int = STEPS_PER_REV) -> str:
    """The firmware's built-in default strategy: every class's float32 taps one after the
    other, their counts, the edges [steps], Ts and the CRC-32 of all taps."""
    t32 = [taps_float32(s.taps) for s in strategy.shapers]
    taps = [float(v) for t in t32 for v in t]
    total = sum(t.size for t in t32)
    edges = edges_steps(strategy, steps_per_rev)
    kinds = ", ".join(f"{s.kind} ({s.n} taps)" for s in strategy.shapers)
    low = name.lower()
    lines = [
        "// Generated by `flyingbelt header --strategy FILE` "
        "(flyingbelt.device.strategy_files.strategy_c_header).",
        "// Do not edit: tests/test_device_strategy_files.py fails if this differs from the "
        "generator.",
        f"// {strategy.name}: {kinds}; edges {list(strategy.edges_rad)} rad = {edges} steps",
        "#pragma once", "#include <stdint.h>", "",
        f"#define {name}_CLASSES {len(t32)}u",
        f"#define {name}_TAPS {total}u",
        f"#define {name}_TS_US {round(strategy.ts_s * 1e6)}u",
        f"#define {name}_CRC32 0x{crc32_of_taps(taps_float32(taps)):08x}u", "",
        f"static const uint32_t {low}_n[{name}_CLASSES] = "
        f"{{{', '.join(f'{t.size}u' for t in t32)}}};",
        f"static const uint32_t {low}_edges[{name}_CLASSES] = "
        f"{{{', '.join(f'{e}u' for e in [*edges, 0])}}};  // K − 1 edges (and a 0)",
        f"static const float {low}_taps[{name}_TAPS] = {{",
    ]
    flat = taps_float32(taps)
    for i in range(0, flat.size, 6):
        lines.append("    " + " ".join(f"{_c_float(v)}f," for v in flat[i:i + 6]))
    lines += ["};", ""]
    return "\n".join(lines)
