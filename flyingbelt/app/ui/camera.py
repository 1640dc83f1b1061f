"""Camera: the source, the live view with detections, IDs, the chosen visitor and the commanded
direction; clicks on the image set the centre, the home direction and the region."""

from __future__ import annotations

import ipywidgets as w
from ipyevents import Event

from flyingbelt.app.camera import CLICK_MODES
from flyingbelt.app.installation import CAMERA_FPS
from flyingbelt.app.live import Loop
from flyingbelt.app.ui.common import EXPECTED, guarded, labelled, message, number_field


class CameraTab:
    def __init__(self, app) -> None:
        self.app = app
        inst = app.inst
        self.source = w.Text(value=inst.settings.source, layout=w.Layout(width="260px"),
                             continuous_update=False,
                             placeholder="synthetic, a camera index or a video file")
        self.source.add_class("fb-source")
        self.run_btn = w.ToggleButton(value=False, description="Start camera", icon="video-camera")
        self.run_btn.add_class("fb-camera-run")
        self.image = w.Image(format="jpeg", layout=w.Layout(width="640px"))
        self.image.add_class("fb-live")
        self.click_mode = w.ToggleButtons(options=CLICK_MODES, value="add region point",
                                          style={"button_width": "auto"})
        self.click_mode.add_class("fb-click-mode")
        clear = w.Button(description="Clear region")
        clear.add_class("fb-clear-roi")
        save = w.Button(description="Save centre, home and region", button_style="primary",
                        layout=w.Layout(width="auto"))
        save.add_class("fb-save-camera")
        self.msg = message("fb-camera-msg")
        range_row, _ = number_field("range_m", "interaction range [m]",
                                    inst.settings.range_m, inst.set, "fb-range")
        self.loop = Loop("camera", CAMERA_FPS, self.step, self.on_loop_error)
        self.events = Event(source=self.image, watched_events=["click"])
        self.events.on_dom_event(self.on_click)
        self.source.observe(self.on_source, "value")
        self.run_btn.observe(lambda ch: self.start() if ch["new"] else self.stop(), "value")
        clear.on_click(guarded(self.msg)(lambda _: self.changed(inst.camera.clear_region())))
        save.on_click(guarded(self.msg, "saved to vision.toml")(lambda _: inst.save_vision()))
        self.widget = w.VBox([
            w.HBox([labelled("source", self.source), self.run_btn]),
            w.HTML("Click on the image to:"), self.click_mode, self.image,
            w.HBox([clear, save]), range_row, self.msg,
            w.HTML("Boxes: the people tracked, with their IDs; red: the visitor the belt faces, "
                   "and the arrow its commanded direction. Cross: the belt's centre, its line "
                   "the home direction; circle: the interaction range; blue: the region.")])

    def changed(self, words: str) -> None:
        self.app.inst.save_vision()
        self.msg.show(f"{words} (saved)", "ok")

    def on_click(self, event) -> None:
        # from the position on the element: the image's own size is unknown to the browser
        # for a moment each time a new frame arrives
        x, y = event.get("relativeX"), event.get("relativeY")
        w_px, h_px = event.get("boundingRectWidth"), event.get("boundingRectHeight")
        if None in (x, y) or not w_px or not h_px:
            return
        cam = self.app.inst.camera.camera
        u, v = x * cam.width / w_px, y * cam.height / h_px
        try:
            self.changed(self.app.inst.camera.click(self.click_mode.value, u, v))
        except EXPECTED as e:
            self.msg.show(str(e), "error")

    def on_source(self, change) -> None:
        try:
            self.app.inst.set("source", change["new"])
        except EXPECTED as e:
            self.msg.show(str(e), "error")
            return
        self.app.inst.close_camera()  # reopened at the next frame
        self.msg.show(f"source: {change['new']}", "ok")

    def step(self) -> None:
        img = self.app.inst.camera_step(view=self.app.showing(self))
        if img is not None:
            self.image.value = img

    def on_loop_error(self, e: Exception) -> None:
        self.msg.show(f"camera: {e}", "error")
        self.run_btn.value = False

    def start(self) -> None:
        @guarded(self.msg)
        def run():
            if self.app.inst.source is None:
                self.app.inst.open_camera()
            self.loop.start()
            self.run_btn.value = True
            self.run_btn.description = "Stop camera"
            self.msg.show("camera running", "ok")

        run()

    def stop(self) -> None:
        self.loop.stop()
        self.run_btn.value = False
        self.run_btn.description = "Start camera"
