"""A real headless Chromium for the view's tests: Debian's `chromium` driven by
Playwright for Python (never `playwright install`: it downloads browsers). Where the
browser or Playwright is missing the tests skip with a one-line reason; `make test`
installs chromium with apt where it runs as root, as CI does."""

from __future__ import annotations

import os
import shutil

import pytest

CHROMIUM = os.environ.get("BLOCKSIM_CHROMIUM", "/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
VIEWPORT = {"width": 1600, "height": 900}


def launch():
    """(playwright, browser), or skip the module with the reason."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("Playwright for Python is not installed (pip install playwright)")
    if not (os.path.isfile(CHROMIUM) or shutil.which(CHROMIUM)):
        pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium)")
    pw = sync_playwright().start()
    try:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
    except Exception as exc:                       # noqa: BLE001 - a browser that cannot start
        pw.stop()
        pytest.skip(f"Chromium at {CHROMIUM} does not start: {str(exc).splitlines()[0]}")
    return pw, browser


class Page:
    """A page opened from a file or URL, with its console errors and requests kept."""

    def __init__(self, browser, url, viewport=VIEWPORT):
        self.errors, self.requests = [], []
        self.page = browser.new_page(viewport=viewport)
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.goto(url)
        self.page.wait_for_function("window.blocksimView && window.blocksimView.ready")
        self.page.evaluate("window.blocksimView.ready")

    def js(self, expression, arg=None):
        return self.page.evaluate(expression, arg)

    def close(self):
        self.page.close()
