"""Soak: the virtual board (lockstep: one 10 ms tick per frame) through a simulated day of
visitors, checked step for step against the Python model of the board.

    .venv/bin/python benchmarks/soak.py              # 24 simulated hours (8.64 M frames)
    .venv/bin/python benchmarks/soak.py --hours 2    # a shorter run

The day is a random walk of what a venue does: nobody there (the idle angle), visitors standing,
walking past, new visitors across the room (jumps of up to 180°), and people circling the belt
for up to three hours (many net turns); the tracker's frames come late (the target holds, then
leaps), early (a frame ahead of the walk) and in bursts (a few glitched frames). In lockstep
every frame is one tick, so "late" and "early" are what the target sequence shows, not timing.

Prints: frames, gaps, errors, dropped replies, skipped lines, the largest difference between the
board's stage and the model's (every tick through the board's trace, and at checkpoints through
STATUS), the position error after the last move (must be < 1 step), and the turns accumulated.
"""

from __future__ import annotations

import argparse
import itertools
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from tqdm import tqdm

from flyingbelt.device import BeltClient
from flyingbelt.device.board_model import BoardModel
from flyingbelt.device.strategies import default_strategy
from flyingbelt.device.virtual import VirtualBoard

RATE_HZ = 100
REV = 10_000


def _segment(rng: np.random.Generator, a: float) -> np.ndarray:
    """One stretch of the day, starting from the current angle ``a`` [deg, unwrapped]."""
    kind = rng.choice(5, p=[0.15, 0.3, 0.3, 0.15, 0.1])
    if kind == 0:  # nobody: the policy sends the idle angle
        return np.full(int(rng.uniform(60, 1200) * RATE_HZ), 0.0)
    if kind == 1:  # a visitor standing, the tracker's noise
        n = int(rng.uniform(10, 300) * RATE_HZ)
        return a + rng.normal(0, 0.5, n)
    if kind == 2:  # walking past
        rate = rng.uniform(10, 40) * rng.choice([-1, 1]) / RATE_HZ
        n = int(rng.uniform(30, 150) / abs(rate * RATE_HZ) * RATE_HZ)
        return a + rate * np.arange(1, n + 1)
    if kind == 3:  # circling the belt, for up to three hours, mostly one way round
        rate = rng.uniform(10, 45) * rng.choice([-1, 1], p=[0.2, 0.8]) / RATE_HZ
        n = int(rng.uniform(600, 3 * 3600) * RATE_HZ)
        return a + rate * np.arange(1, n + 1) + rng.normal(0, 0.3, n)
    return np.full(int(rng.uniform(5, 60) * RATE_HZ), a + rng.uniform(90, 180) *
                   rng.choice([-1, 1]))  # a new visitor across the room


def _disturb(rng: np.random.Generator, seg: np.ndarray) -> np.ndarray:
    """Late frames (hold, then leap), early frames (ahead) and bursts of glitched frames."""
    seg = seg.copy()
    for _ in range(rng.poisson(seg.size / 3000)):
        i = int(rng.integers(0, seg.size))
        k = int(rng.integers(2, 12))
        what = rng.integers(3)
        if what == 0:
            seg[i:i + k] = seg[i]  # late: the target holds, the next frame leaps
        elif what == 1 and i + k < seg.size:
            seg[i] = seg[i + k]  # early: one frame from k ticks ahead
        else:
            seg[i:i + k] += rng.uniform(-45, 45, seg[i:i + k].size)  # a burst of glitches
    return seg


def visitors(hours: float, seed: int) -> np.ndarray:
    """A day's target frames [deg], unwrapped (the tracker reports them wrapped)."""
    rng = np.random.default_rng(seed)
    n = int(hours * 3600 * RATE_HZ)
    out, total, a = [], 0, 0.0
    while total < n:
        seg = _disturb(rng, _segment(rng, a))
        out.append(seg)
        total += seg.size
        a = float(seg[-1])
    return np.concatenate(out)[:n]


def wrapped(path: np.ndarray) -> np.ndarray:
    return (path + 180.0) % 360.0 - 180.0


def _chunks(a: np.ndarray, size: int) -> Iterator[np.ndarray]:
    for i in range(0, a.size, size):
        yield a[i:i + size]


def _unwrapped(st: dict) -> tuple[int, int]:
    turns = int(st.get("turns", 0))
    return int(st["pos"]) + turns * REV, int(st["target"]) + turns * REV


def stream_and_check(belt: BeltClient, angles: np.ndarray, window: int,
                     check_every: int) -> dict:
    """Stream every frame; at each checkpoint compare STATUS with the model."""
    model = BoardModel(default_strategy())  # what the board runs when nothing is stored
    worst = 0
    with tqdm(total=angles.size, unit="frame", unit_scale=True, desc="soak") as bar:
        for chunk in _chunks(angles, check_every):
            belt.stream(chunk, paced=False, window=window)
            model.run(chunk)
            pos, _ = _unwrapped(belt.status())
            worst = max(worst, abs(pos - model.unwrapped_position))
            bar.update(chunk.size)
    return {"model": model, "worst_status": worst}


def trace_difference(trace: Path, angles: np.ndarray, chunk: int = 200_000) -> dict:
    """The board's trace, every tick, against a fresh model run on the same frames."""
    with trace.open("rb") as f:
        rows = sum(buf.count(b"\n") for buf in iter(lambda: f.read(1 << 20), b"")) - 1
    skip = rows - angles.size  # the homing ticks come first
    model = BoardModel(default_strategy())  # what the board runs when nothing is stored
    worst = {"motor_steps": 0.0, "target_steps": 0.0, "shaped_steps": 0.0}
    with trace.open() as f:
        for _ in range(skip + 1):
            f.readline()
        for part in tqdm(list(_chunks(angles, chunk)), desc="trace check", unit="chunk"):
            lines = list(itertools.islice(f, part.size))
            board = np.loadtxt(lines, delimiter=",", ndmin=2)
            got = model.run(part)
            for col, name, mine in ((1, "target_steps", got.target), (2, "shaped_steps",
                                    got.shaped), (3, "motor_steps", got.motor)):
                worst[name] = max(worst[name], float(np.max(np.abs(board[:, col] - mine))))
    return worst


def final_move(belt: BeltClient, to_deg: float, hold_s: float = 10.0) -> tuple[int, dict]:
    """A last visitor at ``to_deg``: hold the target until the shaper has passed; the stage's
    distance from the limited target afterwards [steps]."""
    belt.stream(np.full(int(hold_s * RATE_HZ), to_deg), paced=False, window=32)
    st = belt.status()
    pos, target = _unwrapped(st)
    return abs(pos - target), st


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=24.0, help="simulated hours (default 24)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--window", type=int, default=32, help="frames written before reading")
    ap.add_argument("--check-every", type=int, default=1000, help="frames between STATUS")
    ap.add_argument("--no-trace", action="store_true", help="skip the every-tick comparison")
    args = ap.parse_args()

    path = visitors(args.hours, args.seed)
    net_turns = (path[-1] - path[0]) / 360.0
    angles = wrapped(path)
    with tempfile.TemporaryDirectory() as tmp:
        trace = None if args.no_trace else Path(tmp) / "trace.csv"
        t0 = time.perf_counter()
        with VirtualBoard(flash=Path(tmp) / "flash.bin", lockstep=True, trace=trace) as vb, \
                BeltClient(vb.port, timeout_s=10.0) as belt:
            contract = belt.board.tick_us is not None
            belt.home()
            res = stream_and_check(belt, angles, args.window, args.check_every)
            wall = time.perf_counter() - t0
            err, st = final_move(belt, 120.0)
            skipped = belt.skipped
        model = res["model"]
        model.run(np.full(10 * RATE_HZ, 120.0))
        all_frames = np.concatenate([angles, np.full(10 * RATE_HZ, 120.0)])
        ticks = trace_difference(trace, all_frames) if trace is not None else None

    print(f"simulated {args.hours:g} h: {angles.size} frames in {wall:.0f} s wall "
          f"({angles.size / wall:.0f} frames/s, window {args.window}); firmware "
          f"{st['fw']}{'' if contract else ' (before the link contract: no re-basing)'}")
    print(f"board: frames {st['frames']}, gaps {st['gaps']}, errors {st['errors']}, "
          f"dropped {st.get('dropped', '-')}, limited {st['limited']}, store "
          f"{st.get('store', '-')}; client: skipped {skipped}")
    print(f"turns accumulated: board {st.get('turns', '-')}, model {model.turns}, "
          f"net turns of the visitors' path {net_turns:.1f}")
    print(f"largest |board − model| stage difference: {res['worst_status']} steps at "
          f"{angles.size // args.check_every} STATUS checkpoints")
    if ticks is not None:
        print(f"every tick ({all_frames.size}): stage {ticks['motor_steps']:g} steps, limited "
              f"target {ticks['target_steps']:g} steps, shaped {ticks['shaped_steps']:.4g} steps")
    print(f"position error after the last move: {err} steps (must be < 1); model "
          f"{abs(model.position - model.target)} steps")


if __name__ == "__main__":
    main()
