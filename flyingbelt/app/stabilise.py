"""Stabilise: the identified modes → an input shaper (``flyingbelt.shaping``), its sensitivity
V(ω) with the identified intervals shaded, and the 180° move on the belt's linear model
(``flyingbelt.tuning``)."""

from __future__ import annotations

import io
import math
import warnings
from dataclasses import dataclass

import numpy as np

from flyingbelt.app.fields import FieldError
from flyingbelt.modes import ModalSet
from flyingbelt.shaping import InfeasibleShaperError, Shaper, design
from flyingbelt.shaping.coeffs import crc32_of_taps
from flyingbelt.tuning import ShapedMove, shaped_move

TS_S = 0.01  # the board's 10 ms tick
MOVE_RAD = math.pi


@dataclass(frozen=True)
class Design:
    shaper: Shaper
    move: ShapedMove
    notes: tuple[str, ...]
    modes: ModalSet  # what it was designed for (the identified modes)

    @property
    def crc(self) -> int:
        return crc32_of_taps(self.shaper.taps)

    def words(self) -> str:
        s = self.shaper
        omegas = ", ".join(f"{m.omega:.4f}" for m in self.modes)
        return (f"for the modes at {omegas} rad/s: {s.kind} shaper, {s.n} taps, "
                f"{s.duration_s:.2f} s long (the shortest that cancels the modes: {s.n_min} taps);"
                " residual twist of a 180° move on the "
                f"belt's model {math.degrees(self.move.residual_pkpk()):.3g}° peak to peak; "
                f"CRC {self.crc:08x}")


class Stabiliser:
    """Designs from modes with the installer's options; the belt's linear model is built once,
    on first use (``belt``: a belt TOML, default the paper's)."""

    def __init__(self, belt: str | None = None) -> None:
        self.belt = belt
        self._lin = None

    @property
    def lin(self):
        if self._lin is None:
            from flyingbelt import load_belt
            from flyingbelt.model.linear import linearize

            self._lin = linearize(load_belt(self.belt))
        return self._lin

    def design(self, modes: ModalSet, s_f: float, bands: bool = False,
               max_turn_deg: float = 0.0) -> Design:
        """``FieldError`` (field 'design') with the reason if no shaper can be made."""
        notes = []
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            try:
                if max_turn_deg > 0:
                    from flyingbelt.shaping.turns import design_for_turns

                    if bands:
                        notes.append("turn-robust design: the intervals are not used as bands")
                    shaper = design_for_turns(modes, TS_S, s_f, math.radians(max_turn_deg))
                else:
                    shaper = design(modes, TS_S, s_f, use_bands=bands)
            except (ValueError, InfeasibleShaperError) as e:
                raise FieldError("design", f"no shaper: {e}") from None
        notes += [str(w.message) for w in caught]
        return Design(shaper, shaped_move(self.lin, shaper, MOVE_RAD), tuple(notes), modes)


def figure_png(d: Design, modes: ModalSet, width_in: float = 10.0) -> bytes:
    """Two panels: V(ω) with the identified intervals shaded, and the simulated 180° move."""
    from matplotlib.figure import Figure  # on first use: a faster first page

    from flyingbelt import plots

    fig = Figure(figsize=(width_in, 3.4), dpi=80)
    ax_v, ax_m = fig.subplots(1, 2)
    hi = max(8.0, 1.5 * max(m.omega for m in modes))
    plots.sensitivity({d.shaper.kind: d.shaper}, [m.omega for m in modes],
                      xi=modes[0].xi, ax=ax_v, omega_rad_s=np.linspace(0.3, hi, 400))
    for m in modes:
        if m.band is not None:
            ax_v.axvspan(*m.band, color="tab:orange", alpha=0.3, lw=0)
    ax_v.set_title("residual vibration V(ω); shaded: identified intervals", fontsize=9)
    mv = d.move
    ax_m.plot(mv.t, np.degrees(mv.alpha), label="rotor α (shaped)")
    ax_m.plot(mv.t, np.degrees(mv.alpha - mv.response["torsion_error"]), label="belt ε2")
    ax_m.axvline(d.shaper.duration_s, color="0.6", ls="--", lw=0.8)
    ax_m.set(xlabel="t [s]", ylabel="[deg]")
    ax_m.set_title(f"the 180° move on the belt's model: residual "
                   f"{math.degrees(mv.residual_pkpk()):.2g}° pk-pk", fontsize=9)
    ax_m.legend(fontsize=8)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.15, top=0.9, wspace=0.22)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()
