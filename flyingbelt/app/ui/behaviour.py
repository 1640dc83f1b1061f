"""Behaviour: idle angle and delay, deadband, speed and acceleration limits, home, tracking."""

from __future__ import annotations

import ipywidgets as w

from flyingbelt.app.behaviour import policy_values
from flyingbelt.app.ui.common import guarded, message, number_field

FIELDS = (("idle_deg", "idle angle [°]"), ("idle_delay_s", "idle delay [s]"),
          ("deadband_deg", "deadband [°]"), ("speed_deg_s", "speed limit [°/s]"),
          ("accel_deg_s2", "acceleration limit [°/s²]"))


class BehaviourTab:
    def __init__(self, app) -> None:
        self.app = app
        inst = app.inst
        values = {**policy_values(inst.camera.cfg), "speed_deg_s": inst.settings.speed_deg_s,
                  "accel_deg_s2": inst.settings.accel_deg_s2}
        rows, self.boxes, self.messages = [], {}, {}
        for name, label in FIELDS:
            row, box = number_field(name, label, values[name], inst.set_behaviour,
                                    f"fb-{name.replace('_', '-')}")
            rows.append(row)
            self.boxes[name], self.messages[name] = box, row.children[-1]
        self.msg = message("fb-behaviour-msg")
        home = w.Button(description="Home the belt", icon="home")
        home.add_class("fb-home")
        home.on_click(guarded(self.msg, "homing: turning to the hall sensor…")(
            lambda _: inst.session.home()))
        self.tracking = w.ToggleButton(value=False, description="Tracking off", icon="eye")
        self.tracking.add_class("fb-tracking")
        self._refused = False
        self.tracking.observe(self.on_tracking, "value")
        self.widget = w.VBox([
            w.HTML("The belt returns to the idle angle after the idle delay with nobody in the "
                   "region; it turns only for changes beyond the deadband."),
            *rows, w.HBox([home, self.tracking]), self.msg])

    def on_tracking(self, change) -> None:
        on = change["new"]
        if not on and self._refused:
            self._refused = False  # the switch put back after a refusal: keep its message
            self._style()
            return

        @guarded(self.msg)
        def run():
            self.app.inst.set_tracking(on)
            if on:
                self.app.camera.start()
            self.msg.show("tracking on: the belt follows the nearest visitor" if on else
                          "tracking off", "ok")
            return True

        if run() is None and on:
            self._refused = True
            self.tracking.value = False
        self._style()

    def _style(self) -> None:
        self.tracking.description = "Tracking on" if self.tracking.value else "Tracking off"
        self.tracking.button_style = "success" if self.tracking.value else ""
