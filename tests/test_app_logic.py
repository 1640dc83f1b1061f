"""The installer app's logic, without a browser: settings on disk, calibration, design and
upload, the camera's clicks and live tracking, behaviour, the monitor, the widgets' messages."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from flyingbelt.app.behaviour import UNLIMITED_DEG, limits_args, set_policy
from flyingbelt.app.calibration import Calibration, check_trial
from flyingbelt.app.camera import CameraModel, LiveTracker
from flyingbelt.app.coefficients import CoefficientFiles
from flyingbelt.app.fields import FieldError
from flyingbelt.app.installation import Installation
from flyingbelt.app.monitor import Monitor, wrap_deg
from flyingbelt.app.session import BoardError, Session
from flyingbelt.app.settings import SIMULATED, AppSettings, SettingsStore
from flyingbelt.app.sources import SyntheticSource
from flyingbelt.app.stabilise import Stabiliser, figure_png
from flyingbelt.device.strategies import default_strategy
from flyingbelt.device.strategy_upload import set_crc
from flyingbelt.modes import ModalSet
from flyingbelt.shaping import design, paper_modes
from flyingbelt.shaping.coeffs import crc32_of_taps, load_xml
from flyingbelt.vision.config import load_config
from flyingbelt.vision.geometry import FisheyeCamera
from flyingbelt.vision.synthetic import SceneRenderer


# -- settings ----------------------------------------------------------------------------
def test_vision_settings_round_trip_through_the_vision_loader(tmp_path):
    store = SettingsStore(tmp_path)
    cfg, msgs = store.load_vision()
    assert msgs == []
    model = CameraModel(cfg)
    model.click("set centre", 300, 250)
    model.click("set home direction", 300, 200)  # straight up on the screen: 90° CCW
    for p in [(100, 100), (500, 90), (520, 400), (90, 420)]:
        model.click("add region point", *p)
    cfg = set_policy(set_policy(model.cfg, "idle_delay_s", 42), "deadband_deg", 3.5)
    store.save_vision(cfg)
    back = load_config(store.vision_path)  # the reader `flyingbelt track --config` uses
    assert (back.camera.cx, back.camera.cy) == (300, 250)
    assert math.degrees(back.camera.home_rad) == pytest.approx(90.0)
    assert back.camera.roi_px == ((100, 100), (500, 90), (520, 400), (90, 420))
    assert (back.idle_delay_s, back.threshold_deg) == (42, 3.5)


def test_app_settings_round_trip_and_refusals(tmp_path):
    store = SettingsStore(tmp_path)
    s = AppSettings().with_value("range_m", 3.5).with_value("source", "video.mp4")
    s = s.with_value("trials", [("swing", 10, 24.4)]).with_value("tracking", True)
    store.save_app(s)
    assert store.load_app() == (s, [])
    for name, bad in (("range_m", -1), ("s_f", 1.5), ("speed_deg_s", "fast"),
                      ("accel_deg_s2", math.nan), ("port", "  "), ("colour", 1)):
        with pytest.raises(FieldError) as e:
            s.with_value(name, bad)
        assert e.value.field == name


def test_an_unreadable_file_is_kept_not_overwritten(tmp_path):
    store = SettingsStore(tmp_path)
    store.vision_path.write_text("[camera]\nf_px = -3\n")  # valid TOML, impossible value
    store.app_path.write_text("this is = = not toml")
    cfg, msgs = store.load_vision()
    app, msgs2 = store.load_app()
    assert cfg == load_config(None) and app == AppSettings()
    assert "f_px" in msgs[0] and "vision.toml.unreadable" in msgs[0]
    assert "app.toml.unreadable" in msgs2[0]
    assert (tmp_path / "vision.toml.unreadable").read_text() == "[camera]\nf_px = -3\n"
    assert (tmp_path / "app.toml.unreadable").read_text() == "this is = = not toml"


def test_a_refused_value_leaves_the_saved_file_alone(tmp_path):
    inst = Installation(tmp_path)
    inst.set_behaviour("idle_delay_s", 25)
    inst.set("range_m", 4.0)
    before = (inst.store.vision_path.read_bytes(), inst.store.app_path.read_bytes())
    for name, bad in (("idle_delay_s", -4), ("idle_deg", 720), ("deadband_deg", "x"),
                      ("speed_deg_s", 1e6)):
        with pytest.raises(FieldError, match=r"between|number"):
            inst.set_behaviour(name, bad)
    with pytest.raises(FieldError):
        inst.set("range_m", 0)
    assert (inst.store.vision_path.read_bytes(), inst.store.app_path.read_bytes()) == before
    inst.store.save_app(inst.settings.with_value("tracking", True))
    again = Installation(tmp_path)  # a restart
    assert again.camera.cfg.idle_delay_s == 25 and again.settings.range_m == 4.0
    assert not again.settings.tracking  # never resumed by itself


# -- calibration -------------------------------------------------------------------------
def test_stopwatch_trials_identify_the_period_they_time():
    cal = Calibration()
    periods = {"swing": 2.44, "torsion": 1.685}
    for mode, T in periods.items():
        for k, jitter in enumerate((-0.1, 0.05, 0.08)):
            cal.add(mode, 10 + k, (10 + k) * T + jitter)
    ident = cal.identify_trials()
    for m in ident.modes:
        omega = 2 * math.pi / periods[m.name]
        assert m.omega == pytest.approx(omega, rel=5e-3)
        assert m.omega_ci[0] < omega < m.omega_ci[1]
    bands = cal.modal_set()
    assert all(b.band is not None for b in bands)


def test_bad_trials_and_logs_are_named():
    with pytest.raises(FieldError, match="row 3") as e:
        check_trial(3, "swing", 10, -2)
    assert e.value.field == "row 3 seconds"
    with pytest.raises(FieldError, match="row 1: give the mode a name"):
        check_trial(1, " ", 10, 20)
    cal = Calibration()
    with pytest.raises(FieldError, match="add stopwatch trials"):
        cal.identify_trials()
    with pytest.raises(FieldError, match=r"mylog\.csv.*header"):
        cal.identify_file("mylog.csv", b"when,what\n1,2\n")
    with pytest.raises(FieldError, match="no row 5"):
        cal.remove(4)


def test_a_dropped_time_series_log_is_identified():
    from flyingbelt.params import REPO_ROOT

    data = (REPO_ROOT / "data" / "logs" / "decay_paper.csv").read_bytes()
    ident = Calibration().identify_file("decay_paper.csv", data)
    omegas = sorted(m.omega for m in ident.modes)
    assert omegas[0] == pytest.approx(2.574, rel=2e-3)  # data/logs/truth.toml
    assert omegas[-1] == pytest.approx(3.733, rel=2e-3)


# -- design, files, board ----------------------------------------------------------------
def test_design_words_plot_and_refusals():
    st = Stabiliser()
    modes = ModalSet.from_arrays([2.58, 3.55], 0.01, ["swing", "torsion"])
    d = st.design(modes, 0.15)
    ref = design(modes, 0.01, 0.15)  # the package's design, the same taps
    np.testing.assert_array_equal(d.shaper.taps, ref.taps)
    assert d.crc == crc32_of_taps(ref.taps) and f"{ref.n} taps" in d.words()
    from flyingbelt.tuning import shaped_move

    raw = shaped_move(st.lin, None, math.pi).residual_pkpk()
    assert d.move.residual_pkpk() == shaped_move(st.lin, ref, math.pi).residual_pkpk()
    assert d.move.residual_pkpk() < 0.05 * raw  # the shaped move barely twists the belt
    assert figure_png(d, modes)[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(FieldError, match="swing"):  # turn-robust needs a swing mode
        st.design(ModalSet.from_arrays([2.58, 3.55], 0.01, ["a", "b"]), 0.15, max_turn_deg=180)
    with pytest.raises(FieldError, match="s_f"):
        st.design(modes, 2.0)


def test_coefficient_files_keep_the_previous_set(tmp_path):
    files = CoefficientFiles(tmp_path)
    first, what = files.previous_shaper()
    assert "built-in default" in what
    assert set_crc(first) == set_crc(default_strategy())  # what the firmware runs
    a, b = design(paper_modes(), 0.01, 0.1), design(paper_modes(), 0.01, 0.3)
    files.uploaded(a)
    files.uploaded(b)
    prev, what = files.previous_shaper()
    assert "previous file" in what and crc32_of_taps(prev.taps) == crc32_of_taps(a.taps)
    assert crc32_of_taps(load_xml(files.active).taps) == crc32_of_taps(b.taps)


def test_on_a_virtual_board_upload_restore_limits_and_stop(tmp_path):
    inst = Installation(tmp_path)
    with pytest.raises(BoardError, match="no board connected"):
        inst.session.status()
    info = inst.connect(SIMULATED)
    try:
        assert "flyingbelt" in info
        st = inst.session.status()
        default_crc = int(st["crc"], 16)
        inst.design = Stabiliser().design(paper_modes(), 0.3)
        file_crc, board_crc = inst.upload()
        assert file_crc == board_crc == crc32_of_taps(inst.design.shaper.taps)
        assert int(inst.session.status()["crc"], 16) == file_crc
        restored_file, restored_board, what = inst.restore()  # back to what ran before
        assert restored_board == restored_file == default_crc and "default" in what
        with pytest.raises(BoardError, match="limits"):
            inst.session.set_limits(-UNLIMITED_DEG, UNLIMITED_DEG, 1e5, 720)  # > 3600 °/s
        with pytest.raises(BoardError, match="home it first"):
            inst.set_tracking(True)  # not homed yet
        inst.stop()
        assert inst.session.status()["state"] == "STOPPED"
        assert inst.session.health.ok > 5 and inst.session.health.failed == 1
    finally:
        inst.close()
    assert inst.session.board is None


def test_limits_are_the_settings_with_the_range_left_unlimited():
    lo, hi, v, a = limits_args(AppSettings(speed_deg_s=90, accel_deg_s2=300))
    assert (v, a) == (90, 300)
    assert hi == -lo and hi * 10_000 / 360 >= 1e12  # the firmware's "unlimited"


def test_a_session_to_a_missing_port_says_so():
    s = Session()
    with pytest.raises(BoardError, match="cannot connect to /dev/nonexistent"):
        s.connect("/dev/nonexistent")
    assert not s.connected


# -- camera ------------------------------------------------------------------------------
def test_clicks_set_centre_home_and_region():
    model = CameraModel(load_config(None))
    model.click("set centre", 330, 230)
    model.click("set home direction", 280, 180)  # up and left on screen: 135° CCW from +x
    u, v = 330, 180  # straight up from the centre: 90° CCW from +x, so −45° from home
    angle, _ = model.camera.to_floor(u, v)
    assert math.degrees(angle) == pytest.approx(-45.0)
    for p in [(100, 100), (400, 100), (400, 400)]:
        model.click("add region point", *p)
    assert model.camera.in_roi(350, 150) and not model.camera.in_roi(120, 380)
    model.click("move nearest region point", 110, 390)  # (100, 100) moves
    assert model.camera.roi_px[0] == (110, 390)
    assert model.click("delete nearest region point", 400, 395).endswith("add 1 more")
    assert model.camera.roi_px == ()  # two points: the whole image again
    with pytest.raises(FieldError, match="outside the image"):
        model.click("set centre", 700, 10)
    with pytest.raises(FieldError, match="farther"):
        model.click("set home direction", 331, 231)


def _follow(model: CameraModel, seconds: float):
    """Track the synthetic scene frame by frame; (target, nearest-visitor truth) pairs."""
    scene = SceneRenderer(FisheyeCamera(), fps=10.0, duration_s=seconds)
    tracker = LiveTracker(model, fps=10.0)
    pairs = []
    for t, frame in scene.frames():
        rec, _ = tracker.step(t, frame)
        people = [(math.hypot(x, y), math.atan2(y, x)) for _, x, y in scene.truth(t)
                  if math.hypot(x, y) <= model.range_m]
        pairs.append((rec.target, min(people)[1] if people else None, rec.chosen))
    return pairs


def test_live_tracking_follows_the_nearest_visitor_within_range():
    model = CameraModel(load_config(None), range_m=5.0)
    pairs = _follow(model, 14.0)
    errs = [abs(math.remainder(tgt - truth, 2 * math.pi)) for tgt, truth, _ in pairs[60:]
            if tgt is not None and truth is not None]
    assert len(errs) > 60
    assert np.mean(np.degrees(errs) < 5.0) > 0.9
    near = CameraModel(load_config(None), range_m=0.3)  # everyone walks ≥ 0.6 m away
    assert all(chosen is None for *_, chosen in _follow(near, 7.0))


def test_the_synthetic_source_runs_in_real_time():
    src = SyntheticSource()
    t1, f1 = src.read()
    time.sleep(0.2)
    t2, _ = src.read()
    assert 0.15 < t2 - t1 < 1.0 and f1.shape == (480, 640, 3)


# -- monitor and widgets -----------------------------------------------------------------
def test_monitor_frame_rate_and_window():
    mon = Monitor(window_s=5.0)
    now = time.monotonic()

    class Rec:
        chosen, visitors = 7, [1, 2]

    for k in range(11):
        mon.frame(Rec(), now - 1.0 + 0.1 * k)
    assert mon.fps() == pytest.approx(10.0)
    assert "visitor 7" in mon.words()
    for k in range(10):
        mon.sent(float(k), now - 9 + k)
    assert [c[1] for c in mon.commanded] == [4, 5, 6, 7, 8, 9]  # t >= now - 5 s
    assert mon.figure_png()[:4] == b"\x89PNG"
    assert wrap_deg(350.0) == pytest.approx(-10.0) and wrap_deg(-190) == pytest.approx(170)


def test_the_boards_target_is_shown_on_the_dial_and_its_turns_are_said(tmp_path):
    """The stage turns the shortest way, so its target can be turns from home: the monitor shows
    it on the dial (as the plot does) and says the count with its turns only when there are
    any."""
    from flyingbelt.app.ui import InstallerApp
    from flyingbelt.planning import STEPS_PER_REV

    tab = InstallerApp(tmp_path).monitor
    for steps, dial, turns in ((-STEPS_PER_REV * 332.64 / 360, "27.36", "-332.64° from home"),
                               (STEPS_PER_REV * 90 / 360, "90.00", None),
                               (-STEPS_PER_REV // 2, "-180.00", None)):
        tab.update({"state": "RUN", "target": str(round(steps))}, draw=False)
        text = tab.board.value
        assert f'<span class="fb-board-target">{dial}</span>°' in text, text
        assert (turns in text) if turns else ("from home" not in text), text


def test_widgets_show_messages_not_tracebacks(tmp_path):
    from flyingbelt.app.ui import InstallerApp

    app = InstallerApp(tmp_path)
    box = app.behaviour.boxes["idle_delay_s"]
    box.value = -5
    assert "idle delay must be between 0 and 86400" in app.behaviour.messages["idle_delay_s"].value
    assert app.inst.camera.cfg.idle_delay_s == 10.0
    app.calibrate.seconds.value = 0
    app.calibrate.add_btn.click()  # seconds 0: refused, said next to the table
    assert "row 1" in app.calibrate.msg.value and app.inst.calibration.trials == []
    app.stabilise.upload_btn.click()  # no design, no board: a message
    assert "design a shaper first" in app.stabilise.upload_msg.value
    for mode, seconds in (("swing", 24.4), ("swing", 24.6), ("torsion", 16.8), ("torsion", 17)):
        app.calibrate.mode.value, app.calibrate.seconds.value = mode, seconds
        app.calibrate.add_btn.click()
    app.calibrate.identify_btn.click()
    app.stabilise.designer.wait()  # the design runs in the background
    assert f"{app.inst.design.shaper.n} taps" in app.stabilise.words.value
    assert app.stabilise.plot.value[:4] == b"\x89PNG"
    app.connect.port.value = "/dev/nonexistent"
    app.connect.connect_btn.click()
    assert "cannot connect" in app.connect.msg.value
    assert "Traceback" not in app.connect.msg.value
    app.close()


def test_the_belt_file_is_checked_and_used(tmp_path):
    from flyingbelt.params import PAPER_TOML

    inst = Installation(tmp_path)
    with pytest.raises(FieldError, match=r"nothere\.toml"):
        inst.set("belt", str(tmp_path / "nothere.toml"))
    inst.set("belt", str(PAPER_TOML))
    assert Installation(tmp_path).stabiliser.belt == str(PAPER_TOML)  # after a restart


def test_background_requests_coalesce():
    import threading

    from flyingbelt.app.live import Coalescing

    gate, runs = threading.Event(), []

    def work():
        runs.append(1)
        gate.wait(5)

    job = Coalescing("test", work)
    job.request()
    time.sleep(0.1)
    for _ in range(5):  # while the first run waits: these make one more run, not five
        job.request()
    gate.set()
    job.wait()
    time.sleep(0.1)
    job.wait()
    assert len(runs) == 2


def test_a_video_file_source_loops_and_a_bad_one_is_named(tmp_path):
    import cv2

    from flyingbelt.app.sources import open_source

    path = tmp_path / "clip.avi"
    scene = SceneRenderer(FisheyeCamera(), duration_s=0.5)
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, (640, 480))
    for _, frame in scene.frames():
        out.write(frame)
    out.release()
    src = open_source(str(path))
    frames = [src.read()[1] for _ in range(12)]  # 5 frames in the file: it loops
    assert all(f.shape == (480, 640, 3) for f in frames)
    assert np.abs(frames[0].astype(int) - frames[5].astype(int)).mean() < 3  # frame 0 again
    with pytest.raises(FieldError, match=r"nothere\.avi"):
        open_source(str(tmp_path / "nothere.avi"))


def test_the_app_verb_serves_on_loopback_and_stops_with_its_server(tmp_path):
    import os
    import subprocess
    import sys
    import urllib.request

    import psutil

    from flyingbelt.app.server import free_port
    from flyingbelt.params import REPO_ROOT

    port = free_port()
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT)}
    cmd = [sys.executable, "-c", "import sys; from flyingbelt.cli import main; "
           f"sys.exit(main(['app', '--port', '{port}', '--settings', '{tmp_path}']))"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, env=env)
    children = []
    try:
        line = proc.stdout.readline()
        assert f"http://127.0.0.1:{port}/" in line
        children = psutil.Process(proc.pid).children(recursive=True)
        assert children, "Voilà runs as a child of the command"
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=60) as r:
            assert r.status == 200
    finally:
        proc.terminate()
        proc.wait(30)
    _, alive = psutil.wait_procs(children, timeout=15)
    assert not alive, f"left running: {alive}"
