"""The whole app: a header with the Stop button (on every tab), the tabs, the live status."""

from __future__ import annotations

import html

import ipywidgets as w

from flyingbelt.app.installation import Installation
from flyingbelt.app.live import Loop
from flyingbelt.app.ui.behaviour import BehaviourTab
from flyingbelt.app.ui.calibrate import CalibrateTab
from flyingbelt.app.ui.camera import CameraTab
from flyingbelt.app.ui.common import guarded, message
from flyingbelt.app.ui.connect import ConnectTab
from flyingbelt.app.ui.monitor import MonitorTab
from flyingbelt.app.ui.stabilise import StabiliseTab

TABS = ("Connect", "Calibrate", "Stabilise", "Camera", "Behaviour", "Monitor")
STATUS_HZ = 4.0


class InstallerApp:
    """Builds the widgets; starts nothing until the installer connects or starts the camera."""

    def __init__(self, folder=None) -> None:
        self.inst = Installation(folder)
        self.status_loop = Loop("status", STATUS_HZ, self.poll, self.on_status_error)
        self._polls = 0
        self.connect = ConnectTab(self)
        self.calibrate = CalibrateTab(self)
        self.stabilise = StabiliseTab(self)
        self.camera = CameraTab(self)
        self.behaviour = BehaviourTab(self)
        self.monitor = MonitorTab(self)
        self.msg = message("fb-global-msg")
        if self.inst.messages:
            self.msg.show("; ".join(self.inst.messages), "error")
        stop = w.Button(description="STOP", button_style="danger", icon="stop",
                        layout=w.Layout(width="120px"))
        stop.add_class("fb-stop")
        stop.on_click(guarded(self.msg, "stopped: the belt holds where it is")(self.on_stop))
        self.tab_list = [self.connect, self.calibrate, self.stabilise, self.camera,
                         self.behaviour, self.monitor]
        self.tabs = w.Tab(children=[t.widget for t in self.tab_list], titles=TABS)
        header = w.HBox([w.HTML("<h2 style='margin:4px 16px 4px 0'>flyingbelt installer</h2>"),
                         stop, self.msg])
        self.widget = w.VBox([header, self.tabs])

    def show(self):
        """Display the app; the saved modes' design follows in the background (the page is
        usable at once)."""
        from IPython.display import display

        display(self.widget)
        if self.inst.saved_modes is not None:
            self.stabilise.redesign()
        return self

    def showing(self, tab) -> bool:
        """Is ``tab`` the one on screen (live images are drawn only for it)?"""
        return self.tabs.selected_index == self.tab_list.index(tab)

    def on_stop(self, _=None) -> None:
        self.behaviour.tracking.value = False
        self.inst.stop()

    def poll(self) -> None:
        st = self.inst.poll_status()
        self._polls += 1
        self.connect.show_status(st)
        self.monitor.update(st, draw=self._polls % int(STATUS_HZ) == 0
                            and self.showing(self.monitor))

    def on_status_error(self, e: Exception) -> None:
        self.connect.msg.show(html.unescape(str(e)), "error")

    def close(self) -> None:
        self.camera.stop()
        self.status_loop.stop()
        self.inst.close()
