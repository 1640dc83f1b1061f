"""Stabilise: s_f, robustness, the shaper, V(ω) and the simulated move; download; upload with
verification and one-click restore."""

from __future__ import annotations

import html

import ipywidgets as w

from flyingbelt.app.coefficients import download_link
from flyingbelt.app.fields import FieldError
from flyingbelt.app.live import Coalescing
from flyingbelt.app.stabilise import figure_png
from flyingbelt.app.ui.common import EXPECTED, guarded, labelled, message


class StabiliseTab:
    def __init__(self, app) -> None:
        self.app = app
        s = app.inst.settings
        self.s_f = w.FloatSlider(value=s.s_f, min=0.0, max=1.0, step=0.05,
                                 continuous_update=False, readout_format=".2f")
        self.s_f.add_class("fb-sf")
        self.bands = w.Checkbox(value=s.bands, indent=False, layout=w.Layout(width="auto"),
                                description="robust over the measured intervals (bands)")
        self.bands.add_class("fb-bands")
        self.max_turn = w.FloatText(value=s.max_turn_deg, layout=w.Layout(width="100px"))
        self.max_turn.add_class("fb-max-turn")
        self.belt = w.Text(value=s.belt, placeholder="the paper's belt", continuous_update=False,
                           layout=w.Layout(width="300px"))
        self.belt.add_class("fb-belt")
        self.msg = message("fb-design-msg")
        self.words = w.HTML("")
        self.words.add_class("fb-design")
        self.plot = w.Image(format="png", layout=w.Layout(width="800px"))
        self.plot.add_class("fb-design-plot")
        self.download = w.HTML("")
        self.upload_btn = w.Button(description="Upload to the board", button_style="primary",
                                   layout=w.Layout(width="auto"))
        self.upload_btn.add_class("fb-upload")
        restore = w.Button(description="Restore the previous set", layout=w.Layout(width="auto"))
        restore.add_class("fb-restore")
        self.upload_msg = message("fb-upload-msg")
        self.crcs = w.HTML("")
        self.crcs.add_class("fb-crcs")
        for name, box in (("s_f", self.s_f), ("bands", self.bands),
                          ("max_turn_deg", self.max_turn), ("belt", self.belt)):
            box.observe(lambda ch, name=name: self.on_option(name, ch["new"]), "value")
        self.designer = Coalescing("design", self._redesign)
        self.shown = None
        self.upload_btn.on_click(guarded(self.upload_msg)(self.on_upload))
        restore.on_click(guarded(self.upload_msg)(self.on_restore))
        self.widget = w.VBox([
            w.HTML("A longer shaper is smoother (s_f) and more robust; the shaded bands are the "
                   "measured intervals, the dashed lines the modes."),
            labelled("smoothing s_f", self.s_f), self.bands,
            labelled("largest turn [°] (0: off)", self.max_turn),
            labelled("belt file (the model)", self.belt), self.msg, self.words,
            self.plot, self.download, w.HBox([self.upload_btn, restore]), self.upload_msg,
            self.crcs])

    def on_option(self, name: str, value) -> None:
        try:
            self.app.inst.set(name, value)
        except EXPECTED as e:
            self.msg.show(str(e), "error")
            return
        self.redesign()

    def redesign(self) -> None:
        """Design again in the background (see ``live.Coalescing``)."""
        self.designer.request()

    def _redesign(self) -> None:
        @guarded(self.msg)
        def run():
            inst = self.app.inst
            self.msg.show("designing…", "info")
            d = inst.redesign()
            png = figure_png(d, d.modes)
            self.shown = d  # what the page shows is what Upload sends
            self.words.value = html.escape(d.words())
            self.plot.value = png
            self.download.value = download_link(d.shaper)
            notes = "; ".join(d.notes)
            self.msg.show(f"designed{': ' + notes if notes else ''}", "ok")

        self.upload_btn.disabled = True  # not while the shown design is about to change
        try:
            run()
        finally:
            self.upload_btn.disabled = self.shown is None

    def show_crcs(self, file_crc: int, board_crc: int, what: str) -> None:
        same = file_crc == board_crc
        mark = "✓ the same: verified" if same else "✗ DIFFERENT"
        self.crcs.value = (f'{html.escape(what)}: file CRC <b class="fb-file-crc">{file_crc:08x}'
                           f'</b>, board CRC <b class="fb-board-crc">{board_crc:08x}</b> {mark}')

    def on_upload(self, _=None) -> None:
        self.upload_msg.show("uploading…", "info")
        if self.shown is None:
            raise FieldError("design", "design a shaper first (identify the modes)")
        file_crc, board_crc = self.app.inst.upload(self.shown.shaper)
        self.show_crcs(file_crc, board_crc, "uploaded")
        self.upload_msg.show("uploaded and verified; the previous set can be restored", "ok")

    def on_restore(self, _=None) -> None:
        self.upload_msg.show("restoring…", "info")
        file_crc, board_crc, what = self.app.inst.restore()
        self.show_crcs(file_crc, board_crc, f"restored {what}")
        self.upload_msg.show(f"restored {what}", "ok")
