"""Calibrate: stopwatch trials in a table (or a time-series log) → the modes, in words."""

from __future__ import annotations

import html

import ipywidgets as w

from flyingbelt.app.calibration import check_trial, describe
from flyingbelt.app.ui.common import guarded, message


class CalibrateTab:
    def __init__(self, app) -> None:
        self.app = app
        self.rows = w.VBox()
        self.rows.add_class("fb-trials")
        self.mode = w.Text(value="swing", placeholder="mode", layout=w.Layout(width="140px"))
        self.mode.add_class("fb-new-mode")
        self.cycles = w.FloatText(value=10, layout=w.Layout(width="90px"))
        self.cycles.add_class("fb-new-cycles")
        self.seconds = w.FloatText(value=0, layout=w.Layout(width="110px"))
        self.seconds.add_class("fb-new-seconds")
        self.add_btn = add = w.Button(description="Add trial", icon="plus")
        add.add_class("fb-add-trial")
        self.msg = message("fb-calibrate-msg")
        self.identify_btn = identify = w.Button(description="Identify from the trials",
                                                button_style="primary",
                            layout=w.Layout(width="auto"))
        identify.add_class("fb-identify")
        self.upload = w.FileUpload(accept=".csv,.txt", multiple=False,
                                   description="Identify from a log file",
                                   layout=w.Layout(width="auto"))
        self.upload.add_class("fb-log-upload")
        self.result = w.HTML("")
        self.result.add_class("fb-modes")
        add.on_click(guarded(self.msg)(self.on_add))
        identify.on_click(guarded(self.msg)(self.on_identify))
        self.upload.observe(guarded(self.msg)(self.on_file), "value")
        self.redraw()
        self.widget = w.VBox([
            w.HTML("Time each mode with a stopwatch: count full cycles (10 or more) and enter "
                   "the seconds they took. Three trials per mode or more. Or drop a log file "
                   "(<code>mode,cycles,seconds</code> or a time series <code>t,…</code>)."),
            w.HBox([w.HTML("<b>mode</b>", layout=w.Layout(width="140px")),
                    w.HTML("<b>cycles</b>", layout=w.Layout(width="90px")),
                    w.HTML("<b>seconds</b>", layout=w.Layout(width="110px"))]),
            self.rows, w.HBox([self.mode, self.cycles, self.seconds, add]),
            w.HBox([identify, self.upload]), self.msg, self.result])

    def redraw(self) -> None:
        rows = []
        for i, t in enumerate(self.app.inst.calibration.trials):
            rm = w.Button(description="remove", layout=w.Layout(width="80px"))
            rm.add_class("fb-remove-trial")
            rm.on_click(guarded(self.msg)(lambda _, i=i: self.on_remove(i)))
            cells = [w.HTML(html.escape(t.mode), layout=w.Layout(width="140px")),
                     w.HTML(f"{t.cycles:g}", layout=w.Layout(width="90px")),
                     w.HTML(f"{t.seconds:g}", layout=w.Layout(width="110px")), rm]
            row = w.HBox(cells)
            row.add_class("fb-trial-row")
            rows.append(row)
        self.rows.children = rows

    def on_add(self, _=None) -> None:
        cal = self.app.inst.calibration
        check_trial(len(cal.trials) + 1, self.mode.value, self.cycles.value, self.seconds.value)
        cal.add(self.mode.value, self.cycles.value, self.seconds.value)
        self.app.inst.save_trials()
        self.redraw()
        self.msg.show(f"{len(cal.trials)} trials", "ok")

    def on_remove(self, i: int) -> None:
        self.app.inst.calibration.remove(i)
        self.app.inst.save_trials()
        self.redraw()

    def on_identify(self, _=None) -> None:
        self.show(self.app.inst.calibration.identify_trials())

    def on_file(self, change) -> None:
        files = change["new"]
        if not files:
            return
        f = files[0]
        self.show(self.app.inst.calibration.identify_file(f["name"], bytes(f["content"])))

    def show(self, ident) -> None:
        self.app.inst.identified()
        lines = "".join(f"<li>{html.escape(s)}</li>" for s in describe(ident))
        verdicts = "".join(f"<li>{html.escape(v)}</li>" for v in ident.verdicts) or \
            "<li>nothing unreliable found</li>"
        self.result.value = f"<b>modes</b><ul>{lines}</ul><b>verdicts</b><ul>{verdicts}</ul>"
        self.msg.show(f"{len(ident.modes)} mode(s) identified; next: Stabilise", "ok")
        self.app.stabilise.redesign()
