"""Uploading a move-aware strategy (K shaper classes and the edges between them) to a board.

    US <K> <crc32> <ts_us> <n_1> … <n_K> <edge_1> … <edge_K−1>     (edges in whole steps)
    UC <index> <hex…> …                     every class's taps, class 1 first, 16 per chunk
    UE                                      checked and committed whole (firmware/PROTOCOL.md)

A board announces its router in HELLO (``classes=3``); one that does not runs one shaper only
and is refused before anything is sent; so is a strategy designed for the follower's quantised
rule (``follower_needs``) on a board whose HELLO lacks ``follower=quantised``. After the commit
STATUS must report the same classes, lengths, edges and CRCs, or the upload counts as not
verified.
"""

from __future__ import annotations

import numpy as np

from flyingbelt.device.compat import board_compatibility
from flyingbelt.device.follower_needs import FIRMWARE_A_MAX, FIRMWARE_V_MAX, quantised_classes
from flyingbelt.device.hello import BoardInfo
from flyingbelt.device.protocol import CHUNK_TAPS, encode, upload_lines
from flyingbelt.device.strategy_files import edges_steps, strategy_problems
from flyingbelt.moves.strategy import MoveStrategy
from flyingbelt.planning import STEPS_PER_REV
from flyingbelt.shaping.coeffs import crc32_of_taps
from flyingbelt.shaping.shaper import Shaper
from flyingbelt.units import DEG


def set_crc(coefficients: Shaper | MoveStrategy) -> int:
    """The CRC-32 a board reports (``crc=``) for a shaper or a strategy: of all its taps."""
    if isinstance(coefficients, Shaper):
        return crc32_of_taps(coefficients.taps)
    return crc32_of_taps(all_taps(coefficients))


def all_taps(strategy: MoveStrategy) -> np.ndarray:
    """Every class's float32 taps, class 0 first: what the board stores and CRCs."""
    return np.concatenate([np.asarray(s.taps, dtype="<f4") for s in strategy.shapers])


def strategy_upload_lines(strategy: MoveStrategy,
                          steps_per_rev: int = STEPS_PER_REV) -> list[bytes]:
    """The lines of a strategy's upload; one class is the shaper's UB upload."""
    if len(strategy.shapers) == 1:
        return upload_lines(strategy.shapers[0].taps, strategy.ts_s)
    taps = all_taps(strategy)
    head = encode("US", len(strategy.shapers), f"{crc32_of_taps(taps):08x}",
                  round(strategy.ts_s * 1e6), *[s.n for s in strategy.shapers],
                  *edges_steps(strategy, steps_per_rev))
    body = upload_lines(taps, strategy.ts_s)[1:]  # the same UC chunks and UE
    assert all(len(line) <= 200 for line in body) and CHUNK_TAPS == 16
    return [head, *body]


def uploadable_problems(strategy: MoveStrategy, board: BoardInfo,
                        limits: tuple[float, float] | None = None) -> list[str]:
    """What keeps ``strategy`` off this board ([] if it fits); ``limits``: the stage's speed
    and acceleration [rad/s, rad/s²] if known (else the firmware's defaults)."""
    k = len(strategy.shapers)
    problems = []
    if k > 1 and board.classes < k:
        if board.classes <= 1:
            problems.append(
                f"the board (firmware {board.firmware}) runs one shaper, not a strategy of {k} "
                "classes: update its firmware, or upload one shaper "
                "(`flyingbelt design --strategy h2`)")
        else:
            problems.append(f"it has {k} classes; the board's router runs at most "
                            f"{board.classes}")
    for j, s in enumerate(strategy.shapers):
        where = f"class {j + 1}: " if k > 1 else ""
        problems += [where + p for p in board_compatibility(s, board.tick, board.maxtaps)]
    if k > 1:
        problems += strategy_problems(strategy, max(board.classes, 1))
    if not board.quantised_follower:
        problems += follower_problems(strategy, board, limits)
    return problems


def follower_problems(strategy: MoveStrategy, board: BoardInfo,
                      limits: tuple[float, float] | None = None) -> list[str]:
    """A strategy designed for the quantised follower, on a board that has the rounded one."""
    v_max, a_max = limits if limits is not None else (FIRMWARE_V_MAX, FIRMWARE_A_MAX)
    k = len(strategy.shapers)
    return [
        f"{f'class {d.index + 1}' if k > 1 else 'the shaper'} asks for up to "
        f"{d.accel / DEG:.0f}°/s² on a {d.move_rad / DEG:.0f}° move, but the board's follower "
        f"(firmware {board.firmware}) tracks at most {d.rounded_max / DEG:.0f}°/s² of the "
        f"{a_max / DEG:.0f}°/s² limit and would lag degrees behind: update the firmware to "
        "0.3.0 or later (`flyingbelt fleet update-firmware IMAGE --version 0.3.0`, or re-flash "
        "the board), or choose a strategy designed for this follower, e.g. "
        "`flyingbelt design --strategy move_aware_minimax`"
        for d in quantised_classes(strategy, v_max, a_max)]


def expected_status(strategy: MoveStrategy, steps_per_rev: int = STEPS_PER_REV
                    ) -> dict[str, str]:
    """The STATUS fields a board running ``strategy`` reports."""
    crcs = [crc32_of_taps(s.taps) for s in strategy.shapers]
    edges = edges_steps(strategy, steps_per_rev)
    return {"taps": str(strategy.taps_per_tick), "crc": f"{crc32_of_taps(all_taps(strategy)):08x}",
            "classes": str(len(strategy.shapers)),
            "edges": ",".join(str(e) for e in edges) or "-",
            "class_taps": ",".join(str(s.n) for s in strategy.shapers),
            "class_crc": ",".join(f"{c:08x}" for c in crcs)}


def status_mismatch(strategy: MoveStrategy, status: dict[str, str]) -> list[str]:
    """The STATUS fields that differ from what ``strategy`` should give ([]: verified). A board
    without the strategy fields is checked on ``taps`` and ``crc`` only."""
    want = expected_status(strategy)
    return [f"{k}={status.get(k)} (expected {v})" for k, v in want.items()
            if (k in status or k in ("taps", "crc")) and status.get(k, "").lower() != v]
