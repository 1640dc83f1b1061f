"""Regenerate the test logs in this folder from the nonlinear model (deterministic seeds).

Run: .venv/bin/python data/logs/make_logs.py
"""

from pathlib import Path

from flyingbelt.identify.logs import write_time_series
from flyingbelt.identify.synthetic import Sensor, decay_log, period_trials, truth
from flyingbelt.io import atomic_write_text
from flyingbelt.params import load_belt

HERE = Path(__file__).resolve().parent
XI = 0.01


def main() -> None:
    belt = load_belt()
    note = (f"free decay of the paper's belt (xi = {XI} drag) after a 90 deg move, from the "
            "nonlinear model;\nsensor: 30 Hz +-3 ms jitter, 0.05 deg noise, 0.01 deg steps, "
            "0.002 deg/s drift, 2 % dropped, a 1 s gap. Made by data/logs/make_logs.py")
    t, sig = decay_log(belt, seed=1, duration_s=120.0, xi=XI)
    write_time_series(HERE / "decay_paper.csv", t, sig, note)
    t, sig = decay_log(belt, seed=2, duration_s=15.0, xi=XI, sensor=Sensor(gap_s=None))
    write_time_series(HERE / "decay_short.csv", t, sig, note.replace("90 deg", "90 deg (15 s)"))
    rows = period_trials(belt, seed=3, xi=XI)
    rows.append(("torsion", 9, rows[-1][2]))  # an installer who lost count: 9 cycles, not 10
    text = "# stopwatch trials (0.1 s reaction time), made by data/logs/make_logs.py\n"
    text += "mode,cycles,seconds\n" + "".join(f"{m},{c},{s}\n" for m, c, s in rows)
    atomic_write_text(HERE / "periods_paper.csv", text)
    lines = ["# the damped linear model's modes: the truth behind these logs"]
    for name, omega, xi in truth(belt, XI):
        lines += ["", "[[mode]]", f'name = "{name}"', f"omega_rad_s = {omega!r}", f"xi = {xi!r}"]
    atomic_write_text(HERE / "truth.toml", "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
