"""The app's state without any widget: settings (loaded at start, saved on every change), the
board session, calibration, design, the coefficient files, the camera and the monitor. The
widgets (``flyingbelt.app.ui``) only call this; so do the tests."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from flyingbelt.app import behaviour
from flyingbelt.app.calibration import Calibration, Trial
from flyingbelt.app.camera import CameraModel, LiveTracker, draw, jpeg
from flyingbelt.app.coefficients import CoefficientFiles
from flyingbelt.app.fields import FieldError
from flyingbelt.app.monitor import Monitor
from flyingbelt.app.session import BoardError, Session, steps_to_deg
from flyingbelt.app.settings import AppSettings, SettingsStore
from flyingbelt.app.sources import Prefetch, open_source
from flyingbelt.app.stabilise import Design, Stabiliser

CAMERA_FPS = 15.0  # the live view's rate (the goal in the browser: >= 10)


class Installation:
    def __init__(self, folder: str | Path | None = None) -> None:
        self.store = SettingsStore(folder)
        self.settings, msgs = self.store.load_app()
        # a restarted app never moves the belt by itself: tracking waits for the installer
        self.settings = replace(self.settings, tracking=False)
        self.vision, more = self.store.load_vision()
        modes, more2 = self.store.load_modes()
        self.messages: list[str] = [*msgs, *more, *more2]  # problems found while loading
        self.session = Session(self.store.folder / "virtual_board.flash")
        self.calibration = Calibration([Trial(*t) for t in self.settings.trials])
        self.saved_modes = modes
        self.stabiliser = Stabiliser(self.settings.belt or None)
        self.coefficients = CoefficientFiles(self.store.folder)
        self.camera = CameraModel(self.vision, self.settings.range_m)
        self.monitor = Monitor()
        self.design: Design | None = None
        self.source = None
        self.tracker: LiveTracker | None = None
        self.last_record = None
        self.last_status: dict[str, str] = {}

    # -- settings ------------------------------------------------------------------------
    def set(self, name: str, value) -> AppSettings:
        """Change one app setting; saved at once. ``FieldError``: nothing changed."""
        self.settings = self.settings.with_value(name, value)
        if name == "range_m":
            self.camera.set_range(value)
        if name == "belt":
            self.stabiliser = Stabiliser(self.settings.belt or None)
        self.store.save_app(self.settings)
        return self.settings

    def set_behaviour(self, name: str, value) -> None:
        """Idle angle/delay or deadband (vision.toml), or a speed/acceleration limit
        (app.toml); saved, and sent to the board when one is connected."""
        if name in behaviour.POLICY_LIMITS:
            self.camera.cfg = behaviour.set_policy(self.camera.cfg, name, value)
            self.save_vision()
        else:
            self.set(name, value)
        if self.session.connected:
            self.send_behaviour()

    def send_behaviour(self) -> None:
        cfg = self.camera.cfg
        self.session.set_idle(cfg.idle_deg, cfg.idle_delay_s)
        self.session.set_limits(*behaviour.limits_args(self.settings))

    def save_vision(self) -> None:
        self.vision = self.camera.cfg
        self.store.save_vision(self.vision)

    def save_trials(self) -> None:
        rows = [(t.mode, t.cycles, t.seconds) for t in self.calibration.trials]
        self.set("trials", rows)

    # -- calibrate and stabilise ---------------------------------------------------------
    def modes(self):
        if self.calibration.result is not None:
            return self.calibration.modal_set()
        if self.saved_modes is not None:
            return self.saved_modes
        raise FieldError("modes", "identify the modes first (Calibrate tab)")

    def identified(self) -> None:
        """Keep the identified modes (modes.toml)."""
        self.saved_modes = self.calibration.modal_set()
        self.store.save_modes(self.saved_modes)

    def redesign(self) -> Design:
        s = self.settings
        self.design = self.stabiliser.design(self.modes(), s.s_f, s.bands, s.max_turn_deg)
        return self.design

    def upload(self, shaper=None) -> tuple[int, int]:
        """Upload (the current design by default) with verification; the file's CRC and the
        board's. The previous file is kept for ``restore``."""
        if shaper is None:
            if self.design is None:
                raise FieldError("design", "design a shaper first")
            shaper = self.design.shaper
        from flyingbelt.device.strategy_upload import set_crc

        board_crc = self.session.upload(shaper)  # a shaper, or a strategy (the default)
        self.coefficients.uploaded(shaper)
        return set_crc(shaper), board_crc

    def restore(self) -> tuple[int, int, str]:
        shaper, what = self.coefficients.previous_shaper()
        file_crc, board_crc = self.upload(shaper)
        return file_crc, board_crc, what

    # -- the board -----------------------------------------------------------------------
    def connect(self, port: str) -> list[str]:
        info = self.session.connect(port)
        self.set("port", port)
        self.send_behaviour()
        return info

    def poll_status(self) -> dict[str, str]:
        st = self.session.status()
        self.last_status = st
        self.monitor.board_status(steps_to_deg(int(st.get("pos", 0))),
                                  steps_to_deg(int(st.get("target", 0))))
        return st

    def stop(self) -> None:
        """Tracking off and the stage held where it is now."""
        if self.settings.tracking:
            self.set("tracking", False)
        self.session.stop()

    def set_tracking(self, on: bool) -> None:
        if on:
            if not self.session.connected:
                raise BoardError("tracking: connect a board first (Connect tab)")
            state = self.session.status().get("state", "")
            if state not in ("IDLE", "RUN"):
                raise BoardError(f"tracking: the board is {state}; home it first "
                                 "(Behaviour tab, Home)")
            if self.tracker is not None:
                self.tracker.policy.last_sent = None  # send the current visitor's angle now
        self.set("tracking", on)

    # -- the camera ----------------------------------------------------------------------
    def open_camera(self) -> None:
        self.close_camera()
        self.source = Prefetch(open_source(self.settings.source, CAMERA_FPS))
        self.tracker = LiveTracker(self.camera, CAMERA_FPS)

    def camera_step(self, view: bool = True) -> bytes | None:
        """One frame: track, send the target if tracking, the annotated JPEG (if ``view``: not
        while nobody looks at it)."""
        if self.source is None or self.tracker is None:
            self.open_camera()
        t, frame = self.source.read()
        rec, tracks = self.tracker.step(t, frame)
        self.last_record = rec
        self.monitor.frame(rec)
        if self.settings.tracking and rec.sent is not None and self.session.connected:
            deg = math.degrees(rec.sent)
            try:
                self.session.target(deg)
                self.monitor.sent(deg)
            except BoardError:
                pass  # counted in the link's health (Monitor); the next frame tries again
        return jpeg(draw(frame, self.camera, rec, tracks)) if view else None

    def scene_time(self) -> float | None:
        src = self.source
        return src.now() if src is not None and getattr(src, "scene", None) else None

    def close_camera(self) -> None:
        if self.source is not None:
            self.source.close()
            self.source = None

    def close(self) -> None:
        self.session.disconnect()
        self.close_camera()
