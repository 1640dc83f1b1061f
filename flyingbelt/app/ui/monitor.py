"""Monitor: the commanded angle and the board's target over time, the current visitor, the
frame rate and the link's health."""

from __future__ import annotations

import html

import ipywidgets as w

from flyingbelt.app.monitor import wrap_deg
from flyingbelt.app.session import steps_to_deg


class MonitorTab:
    def __init__(self, app) -> None:
        self.app = app
        self.words = w.HTML("")
        self.words.add_class("fb-monitor-words")
        self.board = w.HTML("")
        self.board.add_class("fb-monitor-board")
        self.plot = w.Image(format="png", layout=w.Layout(width="720px"))
        self.plot.add_class("fb-monitor-plot")
        self.widget = w.VBox([self.words, self.board, self.plot])

    def update(self, st: dict[str, str], draw: bool) -> None:
        inst = self.app.inst
        self.words.value = html.escape(inst.monitor.words()) + "<br>link: " + html.escape(
            inst.session.health.words(inst.session.client))
        t = inst.scene_time()
        scene = "" if t is None else f' at scene time <span class="fb-scene-t">{t:.2f}</span> s'
        target = steps_to_deg(int(st.get("target", 0)))
        self.board.value = (f'board: {html.escape(st.get("state", "?"))}, target '
                            f'<span class="fb-board-target">{wrap_deg(target):.2f}</span>°'
                            f'{scene}{turns_words(target)}')
        if draw:
            self.plot.value = inst.monitor.figure_png()


def turns_words(target_deg: float) -> str:
    """The board's target counted from home with its whole turns, when it has any: the stage
    turns the shortest way, so after a while of tracking it can be turns away from home."""
    if abs(target_deg - wrap_deg(target_deg)) < 0.005:
        return ""
    return f" ({target_deg:.2f}° from home, whole turns counted)"
