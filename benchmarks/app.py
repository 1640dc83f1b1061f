"""The installer app in headless Chromium: server start → first interactive page, slider
release → updated plot, live view frames per second in the browser; medians of several runs,
each against a baseline in the same process (a one-widget notebook under the same Voilà; the
design and its figure computed in-process; the camera step in-process).
Run: .venv/bin/python benchmarks/app.py
"""

import statistics
import tempfile
import time
from pathlib import Path

import nbformat
import psutil
from playwright.sync_api import sync_playwright

from flyingbelt.app import browser, server
from flyingbelt.app.installation import CAMERA_FPS, Installation
from flyingbelt.app.settings import SettingsStore
from flyingbelt.app.stabilise import Stabiliser, figure_png
from flyingbelt.identify import identify_log
from flyingbelt.params import REPO_ROOT

RUNS = 5


def kernel_cpu_s(voila_pid: int) -> float:
    """CPU seconds used so far by Voilà's kernels (load-independent, unlike wall time)."""
    total = 0.0
    for p in psutil.Process(voila_pid).children(recursive=True):
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.NoSuchProcess:
            pass
    return total


def page_ready_s(chromium, folder: Path, notebook: Path, selector: str) -> float:
    t0 = time.perf_counter()
    proc, url = server.start(settings=folder, notebook=notebook)
    try:
        page = chromium.new_page()
        page.goto(url, timeout=120_000)
        page.wait_for_selector(selector, timeout=120_000)
        dt = time.perf_counter() - t0
        page.close()
    finally:
        server.stop(proc)
    return dt


def slider_to_plot_s(page, pid: int) -> tuple[list[float], list[float]]:
    browser.tab(page, "Stabilise")
    page.wait_for_function("() => document.querySelector('.fb-design').innerText.includes('taps')",
                           timeout=120_000)  # the saved modes' design is on the page
    time.sleep(1.0)
    handle = page.locator(".fb-sf .noUi-handle")
    times, cpu = [], []
    for k in range(RUNS):
        src = page.get_attribute(".fb-design-plot", "src")
        box = handle.bounding_box()
        x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
        page.mouse.move(x, y)
        page.mouse.down()
        page.mouse.move(x + (25 if k % 2 == 0 else -25), y, steps=5)
        c0, t0 = kernel_cpu_s(pid), time.perf_counter()
        page.mouse.up()
        page.wait_for_function(
            "s => document.querySelector('.fb-design-plot').getAttribute('src') !== s", arg=src,
            timeout=60_000)
        times.append(time.perf_counter() - t0)
        cpu.append(kernel_cpu_s(pid) - c0)
        time.sleep(0.5)  # the kernel idle again before the next release
    return times, cpu


def live_fps(page, pid: int, seconds: float = 4.0) -> tuple[list[float], list[float]]:
    browser.tab(page, "Camera")
    page.click(".fb-camera-run")
    page.wait_for_selector(".fb-live[src]", timeout=60_000)
    time.sleep(2.0)  # the background model learns the empty floor
    counts, cpu = [], []
    for _ in range(RUNS):
        c0 = kernel_cpu_s(pid)
        n = page.evaluate("""ms => new Promise(r => {
            const im = document.querySelector('.fb-live'); let c = 0;
            const o = new MutationObserver(() => c++);
            o.observe(im, {attributes: true, attributeFilter: ['src']});
            setTimeout(() => { o.disconnect(); r(c); }, ms); })""", seconds * 1e3)
        counts.append(n / seconds)
        cpu.append((kernel_cpu_s(pid) - c0) / max(n, 1))
    page.click(".fb-camera-run")
    return counts, cpu


def baselines(folder: Path) -> tuple[float, float]:
    """(design + figure in-process [s], camera steps per second in-process)."""
    modes = identify_log(REPO_ROOT / "data" / "logs" / "periods_paper.csv").modal_set()
    st = Stabiliser()
    st.design(modes, 0.15)
    design_s = []
    for k in range(RUNS):
        t0 = time.perf_counter()
        figure_png(st.design(modes, 0.1 + 0.05 * k), modes)
        design_s.append(time.perf_counter() - t0)
    inst = Installation(folder / "baseline")
    inst.open_camera()
    for _ in range(5):
        inst.camera_step()
    rates = []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        for _ in range(20):
            inst.camera_step()
        rates.append(20 / (time.perf_counter() - t0))
    inst.close()
    return statistics.median(design_s), statistics.median(rates)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        modes = identify_log(REPO_ROOT / "data" / "logs" / "periods_paper.csv").modal_set()
        SettingsStore(folder / "app").save_modes(modes)  # the app opens with a design
        plain = folder / "plain.ipynb"
        nb = nbformat.v4.new_notebook()
        nb.cells = [nbformat.v4.new_code_cell(
            "import ipywidgets as w\nb = w.Button(description='x')\nb.add_class('fb-stop')\nb")]
        nbformat.write(nb, plain)
        with sync_playwright() as p:
            chromium = browser.launch(p)
            starts = [page_ready_s(chromium, folder / "app", server.NOTEBOOK, ".fb-stop")
                      for _ in range(3)]
            plains = [page_ready_s(chromium, folder / "plain", plain, ".fb-stop")
                      for _ in range(3)]
            proc, url = server.start(settings=folder / "app")
            try:
                page = browser.open_app(chromium, url)
                slider, slider_cpu = slider_to_plot_s(page, proc.pid)
                fps, frame_cpu = live_fps(page, proc.pid)
            finally:
                server.stop(proc)
            chromium.close()
        design_s, step_rate = baselines(folder)
    start, base = statistics.median(starts), statistics.median(plains)
    print(f"server start -> first interactive page: {start:.1f} s (median of 3; a one-widget "
          f"notebook under the same Voila: {base:.1f} s, ratio {start / base:.1f})")
    med = statistics.median(slider)
    print(f"slider release -> updated plot: {1e3 * med:.0f} ms (median of {RUNS}; goal <= 500 ms;"
          f" design + figure in-process {1e3 * design_s:.0f} ms, ratio {med / design_s:.1f}); "
          f"kernel CPU per update {1e3 * statistics.median(slider_cpu):.0f} ms")
    f = statistics.median(fps)
    per = statistics.median(frame_cpu)
    print(f"live view in the browser: {f:.1f} frames/s (median of {RUNS} windows of 4 s; goal >= "
          f"10; capped at {CAMERA_FPS:g} in the app); camera step in-process "
          f"{step_rate:.0f} steps/s; "
          f"kernel CPU per frame shown {1e3 * per:.0f} ms (one free core: "
          f"{min(CAMERA_FPS, 1 / per):.0f} frames/s)")
    print(f"load average while measuring: {psutil.getloadavg()[0]:.1f} on {psutil.cpu_count()} "
          "cores")


if __name__ == "__main__":
    main()
