"""Headless Chromium for the browser test and the benchmark: Debian's ``/usr/bin/chromium``
driven by Playwright (Playwright's own browser download is not used)."""

from __future__ import annotations

import os
import shutil

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


def chromium_path() -> str | None:
    return os.environ.get("FLYINGBELT_CHROMIUM") or shutil.which("chromium") or None


def launch(playwright):
    path = chromium_path()
    if path is None:
        raise RuntimeError("no Chromium found: apt-get install chromium (or set "
                           "FLYINGBELT_CHROMIUM)")
    return playwright.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)


def open_app(browser, url: str, timeout_s: float = 120.0):
    """A page with the app loaded and its widgets drawn (the Stop button is there)."""
    page = browser.new_page(viewport={"width": 1280, "height": 1100})
    page.goto(url, timeout=timeout_s * 1e3)
    page.wait_for_selector(".fb-stop", timeout=timeout_s * 1e3)
    return page


def tab(page, title: str) -> None:
    page.get_by_role("tab", name=title).click()
