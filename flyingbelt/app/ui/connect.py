"""Connect: a serial port or the simulated ESP32, and the board's live status."""

from __future__ import annotations

import html

import ipywidgets as w

from flyingbelt.app.session import available_ports, steps_to_deg
from flyingbelt.app.ui.common import guarded, labelled, message

SHOWN = (("state", "state"), ("pos", "position"), ("target", "target"), ("crc", "shaper CRC"),
         ("taps", "shaper taps"), ("frames", "frames"), ("gaps", "gaps"), ("errors", "errors"),
         ("store", "stored set"), ("fw", "firmware"), ("proto", "protocol"))


def status_html(st: dict[str, str]) -> str:
    rows = []
    for key, label in SHOWN:
        if key not in st:
            continue
        v = st[key]
        if key in ("pos", "target"):
            v = f"{steps_to_deg(int(v)):.2f}° ({v} steps)"
        rows.append(f'<tr><td>{label}</td><td class="fb-status-{key}"><b>{html.escape(v)}'
                    "</b></td></tr>")
    return '<table class="fb-status">' + "".join(rows) + "</table>"


class ConnectTab:
    def __init__(self, app) -> None:
        self.app = app
        inst = app.inst
        self.port = w.Combobox(value=inst.settings.port, options=available_ports(),
                               ensure_option=False, layout=w.Layout(width="320px"))
        self.port.add_class("fb-port")
        refresh = w.Button(description="Refresh list", icon="refresh")
        self.connect_btn = w.Button(description="Connect", button_style="primary")
        self.connect_btn.add_class("fb-connect")
        disconnect = w.Button(description="Disconnect")
        disconnect.add_class("fb-disconnect")
        self.msg = message("fb-connect-msg")
        self.status = w.HTML("<i>not connected</i>")
        self.status.add_class("fb-status-box")
        self.health = w.HTML("")
        self.health.add_class("fb-health")
        refresh.on_click(lambda _: setattr(self.port, "options", available_ports()))
        self.connect_btn.on_click(guarded(self.msg)(self.on_connect))
        disconnect.on_click(guarded(self.msg)(self.on_disconnect))
        self.widget = w.VBox([
            w.HTML("Choose the board's serial port, or the simulated ESP32 to try everything "
                   "without hardware."),
            labelled("port", self.port), w.HBox([self.connect_btn, disconnect, refresh]),
            self.msg, self.status, self.health])

    def on_connect(self, _=None) -> None:
        self.msg.show("connecting…", "info")
        info = self.app.inst.connect(self.port.value)
        self.msg.show(f"connected to {self.app.inst.session.port}: {' '.join(info)}", "ok")
        self.app.status_loop.start()

    def on_disconnect(self, _=None) -> None:
        self.app.status_loop.stop()
        self.app.inst.session.disconnect()
        self.status.value = "<i>not connected</i>"
        self.msg.show("disconnected", "info")

    def show_status(self, st: dict[str, str]) -> None:
        self.status.value = status_html(st)
        self.health.value = "link: " + html.escape(
            self.app.inst.session.health.words(self.app.inst.session.client))
