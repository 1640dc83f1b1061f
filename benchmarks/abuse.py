"""Abuse: what a venue does to the link and the board, against the virtual board, as a table of
outcomes (experiment, trials, outcome counts).

    .venv/bin/python benchmarks/abuse.py [--trials 20]

Experiments: garbage on the line (then a `status` must work), a writer that never reads (the
board must keep ticking), two clients (the second gets "in use"), a client killed mid-upload and
the board killed mid-commit (the old or the new set, never a mix), a damaged flash (each kind
must boot as store=corrupt), a shaper for another sample time (refused at the host and at the
board). Whatever the firmware does is reported as seen; nothing is assumed.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import numpy as np
import serial
from tqdm import tqdm

from flyingbelt.device import BeltClient, DeviceError
from flyingbelt.device.protocol import decode, encode, upload_lines
from flyingbelt.device.strategies import default_strategy
from flyingbelt.device.strategy_upload import set_crc
from flyingbelt.device.virtual import VirtualBoard
from flyingbelt.shaping import default_shaper
from flyingbelt.shaping.coeffs import crc32_of_taps
from flyingbelt.shaping.shaper import Shaper

Row = tuple[str, int, Counter]


def _status(port: str) -> dict[str, str]:
    with BeltClient(port, timeout_s=3.0) as belt:
        return belt.status()


def _dropped(st: dict) -> str:
    if "dropped" not in st:
        return "dropped not reported"
    return "replies dropped and counted" if int(st["dropped"]) > 0 else "none dropped"


def _other_shaper(seed: int) -> Shaper:
    """A valid shaper whose CRC differs from the default's (a smoothed moving average)."""
    n = 200 + seed % 50
    taps = np.hanning(n + 2)[1:-1]
    return Shaper(taps / taps.sum(), 0.01, kind="file")


def garbage(trials: int, tmp: Path) -> Row:
    rng = random.Random(7)
    makers: list[Callable[[], bytes]] = [
        lambda: bytes(rng.randrange(256) for _ in range(rng.randrange(1, 600))),
        lambda: b"\x00" * rng.randrange(1, 4),
        lambda: b"T 12 4" if rng.random() < 0.5 else b"UC 0 3c23d7",
        lambda: bytes(rng.randrange(32, 127) for _ in range(rng.randrange(201, 900))),
    ]
    out = Counter()
    with VirtualBoard(flash=tmp / "g.bin", lockstep=True) as vb:
        for i in range(trials):
            with serial.Serial(vb.port, 115200, timeout=0.2) as ser:
                ser.write(makers[i % len(makers)]().replace(b"\n", b""))
            try:
                _status(vb.port)
                out["status works"] += 1
            except DeviceError as e:
                out[f"status fails: {str(e)[:40]}"] += 1
    return "garbage on the line, then status", trials, out


def writer_never_reads(trials: int, tmp: Path) -> Row:
    """Lockstep: frames written without reading any reply; then every frame must have been
    handled (the board ticked through them) and the unread replies counted as dropped."""
    out = Counter()
    n = 20_000
    with VirtualBoard(flash=tmp / "w.bin", lockstep=True) as vb:
        with BeltClient(vb.port) as belt:
            belt.home()
        for _ in range(trials):
            before = int(_status(vb.port)["frames"])
            with serial.Serial(vb.port, 115200, timeout=1, write_timeout=5) as ser:
                blob = b"".join(encode("T", k + 1, f"{(k % 3600) * 0.1:.1f}") for k in range(n))
                try:
                    ser.write(blob)
                    ser.flush()
                except serial.SerialTimeoutException:
                    out["the board stopped reading (write timed out)"] += 1
                time.sleep(0.5)
            st = _status(vb.port)
            done = int(st["frames"]) - before
            key = "ticked through all" if done == n else f"ticked {done} of {n}"
            out[f"{key}, {_dropped(st)}"] += 1
    return "a writer that never reads (lockstep)", trials, out


def writer_never_reads_realtime(trials: int, tmp: Path) -> Row:
    """Real time: a target, then STATUS lines flooded for 3 s without reading; the stage must
    have moved meanwhile (the tick never waits on the link)."""
    out = Counter()
    with VirtualBoard(flash=tmp / "r.bin") as vb:
        with BeltClient(vb.port, timeout_s=5) as belt:
            belt.home(timeout_s=60)
        for t in range(trials):
            start = int(_status(vb.port)["pos"])
            goal = 90.0 if t % 2 == 0 else 0.0
            with serial.Serial(vb.port, 115200, timeout=1, write_timeout=0.5) as ser:
                ser.write(b"\n" + encode("T", 1, f"{goal:.1f}"))
                stop = time.monotonic() + 3.0
                blocked = False
                while time.monotonic() < stop:
                    try:
                        ser.write(b"STATUS\n" * 200)
                    except serial.SerialTimeoutException:
                        blocked = True
            st = _status(vb.port)
            moved = abs(int(st["pos"]) - start) > 100
            out[f"stage {'moved' if moved else 'frozen'}"
                f"{', writes blocked' if blocked else ''}, {_dropped(st)}"] += 1
    return "a writer that never reads (real time, 3 s)", trials, out


def two_clients(trials: int, tmp: Path) -> Row:
    out = Counter()
    with VirtualBoard(flash=tmp / "t.bin", lockstep=True) as vb:
        for _ in range(trials):
            with BeltClient(vb.port) as first:
                try:
                    BeltClient(vb.port).open().close()
                    out["second one got in"] += 1
                except DeviceError as e:
                    ok = "in use by another program" in str(e)
                    out["second: in use" if ok else f"second: {str(e)[:40]}"] += 1
                first.status()
    return "two clients on one port", trials, out


_KILLER = """import os, signal, sys, serial
lines = open(sys.argv[2], 'rb').read().split(b'\\n')[:-1]
with serial.Serial(sys.argv[1], 115200, timeout=2) as s:
    for line in lines[:int(sys.argv[3])]:
        s.write(line + b'\\n'); s.readline()
    os.kill(os.getpid(), signal.SIGKILL)
"""


def kill_mid_upload(trials: int, tmp: Path) -> Row:
    """A client process SIGKILLed after k of the upload's lines (k uniform, UE included)."""
    out = Counter()
    script = tmp / "killer.py"
    script.write_text(_KILLER)
    rng = random.Random(3)
    with VirtualBoard(flash=tmp / "k.bin", lockstep=True) as vb:
        for t in range(trials):
            old = int(_status(vb.port)["crc"], 16)
            new_shaper = _other_shaper(t)
            new = crc32_of_taps(new_shaper.taps)
            lines = upload_lines(new_shaper.taps, new_shaper.ts_s)
            (tmp / "lines.txt").write_bytes(b"".join(lines))
            k = rng.randrange(1, len(lines) + 1)
            subprocess.run([sys.executable, str(script), vb.port, str(tmp / "lines.txt"), str(k)],
                           capture_output=True, timeout=30)
            got = int(_status(vb.port)["crc"], 16)
            out["old set" if got == old else "new set" if got == new else "a mix"] += 1
    return "client killed mid-upload", trials, out


def kill_board_mid_commit(trials: int, tmp: Path) -> Row:
    """The board SIGKILLed 0-3 ms after UE was sent (a power cut during the commit), then
    restarted on the same flash."""
    out = Counter()
    flash = tmp / "c.bin"
    rng = random.Random(5)
    for t in range(trials):
        with VirtualBoard(flash=flash, lockstep=True) as vb:
            old = int(_status(vb.port)["crc"], 16)
            new_shaper = _other_shaper(t)
            new = crc32_of_taps(new_shaper.taps)
            lines = upload_lines(new_shaper.taps, new_shaper.ts_s)
            with serial.Serial(vb.port, 115200, timeout=2) as ser:
                ser.write(b"\n")
                time.sleep(0.05)
                ser.reset_input_buffer()
                for line in lines[:-1]:
                    ser.write(line)
                    decode(ser.readline())
                ser.write(lines[-1])
                time.sleep(rng.uniform(0, 0.003))
                vb.proc.send_signal(signal.SIGKILL)
                vb.proc.wait()
            vb.proc = None
        with VirtualBoard(flash=flash, lockstep=True) as vb:
            st = _status(vb.port)
        got = int(st["crc"], 16)
        what = "old set" if got == old else "new set" if got == new else "a mix"
        out[f"{what}, store={st.get('store', '?')}"] += 1
    return "board killed mid-commit (power cut)", trials, out


def _damage(kind: str, blob: bytes, rng: random.Random) -> bytes:
    if kind == "zero-length":
        return b""
    if kind == "truncated":
        return blob[: rng.randrange(1, len(blob))]
    if kind == "zeroed":
        return bytes(len(blob))
    b = bytearray(blob)  # one bit flipped
    i = rng.randrange(len(b))
    b[i] ^= 1 << rng.randrange(8)
    return bytes(b)


def corrupt_flash(trials: int, tmp: Path) -> list[Row]:
    rows = []
    rng = random.Random(11)
    flash = tmp / "d.bin"
    with VirtualBoard(flash=flash, lockstep=True) as vb, BeltClient(vb.port) as belt:
        belt.upload(_other_shaper(1))
    good = flash.read_bytes()
    default_crc = set_crc(default_strategy())  # the firmware's built-in strategy
    for kind in ("zero-length", "truncated", "zeroed", "one bit flipped"):
        out = Counter()
        for _ in range(trials):
            flash.write_bytes(_damage(kind, good, rng))
            with VirtualBoard(flash=flash, lockstep=True) as vb:
                st = _status(vb.port)
            runs = "default" if int(st["crc"], 16) == default_crc else "another set"
            out[f"store={st.get('store', '?')}, runs {runs}, errors={st['errors']}"] += 1
        rows.append((f"flash damaged: {kind}", trials, out))
    return rows


def ts_mismatch(trials: int, tmp: Path) -> list[Row]:
    host, board = Counter(), Counter()
    five_ms = Shaper(default_shaper().taps, 0.005)
    with VirtualBoard(flash=tmp / "s.bin", lockstep=True) as vb:
        for _ in range(trials):
            with BeltClient(vb.port) as belt:
                try:
                    belt.upload(five_ms)
                    host["uploaded"] += 1
                except DeviceError as e:
                    host["refused at the host" if "tick" in str(e) else str(e)[:40]] += 1
            with serial.Serial(vb.port, 115200, timeout=2) as ser:
                ser.write(b"\n")
                time.sleep(0.05)
                ser.reset_input_buffer()
                ser.write(upload_lines(five_ms.taps, five_ms.ts_s)[0])
                r = decode(ser.readline())
                board["accepted UB" if r.ok else f"ERR {r.code} {r.text.split()[0]}"] += 1
    return [("Ts = 5 ms upload, at the host", trials, host),
            ("Ts = 5 ms UB line, at the board", trials, board)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20, help="trials per experiment")
    args = ap.parse_args()
    n = args.trials
    experiments = [garbage, writer_never_reads, writer_never_reads_realtime, two_clients,
                   kill_mid_upload, kill_board_mid_commit, corrupt_flash, ts_mismatch]
    trials = {writer_never_reads: max(1, n // 10), writer_never_reads_realtime: max(1, n // 10)}
    rows: list[Row] = []
    with tempfile.TemporaryDirectory() as tmp:
        for exp in tqdm(experiments, desc="abuse", unit="experiment"):
            try:
                got = exp(trials.get(exp, n), Path(tmp))
            except Exception as e:  # report what was seen, keep going
                got = (exp.__name__, 0, Counter({f"experiment failed: {e!s:.60}": 1}))
            rows.extend(got if isinstance(got, list) else [got])
    with VirtualBoard(lockstep=True) as vb, BeltClient(vb.port) as belt:
        fw = f"firmware {belt.board.firmware}, HELLO tick_us={belt.board.tick_us}"
    print(f"\n{fw}; {os.cpu_count()} cores\n")
    print("| experiment | trials | outcomes |")
    print("| --- | --- | --- |")
    for name, k, out in rows:
        print(f"| {name} | {k} | {'; '.join(f'{v} × {o}' for o, v in out.most_common())} |")


if __name__ == "__main__":
    main()
