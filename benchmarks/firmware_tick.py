"""Cost of one FIR tick of the firmware core with the paper's shaper length (474 taps), in
instructions (callgrind: repeatable) and ns (median of 5 runs), against a 1-tap baseline in
the same run; the router with the default strategy's classes (474 + 580 taps: every class
moving, and one held still) against the single 474-tap FIR; and the RAM the shaper needs.
Run: .venv/bin/python benchmarks/firmware_tick.py
"""

import re
import shutil
import statistics
import subprocess
import tempfile
from pathlib import Path

from flyingbelt.device.virtual import BUILD_DIR, build

BENCH = BUILD_DIR / "fb_tick_bench"


def instructions(taps: int | str, ticks: int, *mode: str) -> int:
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "cg.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                        str(BENCH), str(taps), str(ticks), *mode], capture_output=True,
                       check=True)
        text = out.read_text()
    return int(re.search(r"^summary: (\d+)", text, re.M).group(1))


def ns_per_tick(taps: int) -> float:
    runs = []
    for _ in range(5):
        r = subprocess.run([str(BENCH), str(taps), "20000"], capture_output=True, text=True,
                           check=True)
        runs.append(float(re.search(r"ns_per_tick=([\d.]+)", r.stdout).group(1)))
    return statistics.median(runs)


def main() -> None:
    build()
    ram = re.search(r"ram_bytes=(\d+)", subprocess.run(
        [str(BENCH), "1", "1"], capture_output=True, text=True).stdout).group(1)
    if shutil.which("valgrind"):
        per = {}
        for taps in (474, 1):
            per[taps] = (instructions(taps, 2000) - instructions(taps, 0)) / 2000
        print(f"instructions per tick: {per[474]:.0f} with 474 taps, {per[1]:.0f} with 1 tap "
              f"(ratio {per[474] / per[1]:.0f}x; callgrind)")
        for mode in ("worst", "held"):
            r = (instructions("474,580", 2000, mode) - instructions("474,580", 0, mode)) / 2000
            print(f"router, classes 474 + 580 taps, {mode}: {r:.0f} instructions per tick "
                  f"({r / per[474]:.2f}x the single 474-tap FIR)")
    t474, t1 = ns_per_tick(474), ns_per_tick(1)
    print(f"ns per tick on this host: {t474:.0f} with 474 taps, {t1:.0f} with 1 tap "
          f"(median of 5; ratio {t474 / t1:.0f}x)")
    print(f"FIR RAM: {ram} bytes static (taps + ring for 4096 taps, float32); "
          f"the coefficient store adds 2 x 16 KiB (active + staging)")


if __name__ == "__main__":
    main()
