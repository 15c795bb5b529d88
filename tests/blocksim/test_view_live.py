"""`blocksim view --serve` in a real headless Chromium: the real command in a subprocess
(tornado on 127.0.0.1), its token (403 without it), no route to other files, the form's
error for a bad value equal to the command line's, and a run of the mass-spring-damper
with k = 8 whose rows arrive in the page while it runs, stopped, its partial result kept.

Expected values: the command line's own message (`blocksim check --set k=8*`), the
saved partial npz, and an independent run of the same diagram with k = 8 (and k = 4,
which must differ) by `simulate`."""

from __future__ import annotations

import os
import subprocess
import sys
import urllib.error
import urllib.request

import numpy as np
import pytest

import blocksim
from blocksim import Result
from view_browser import Page, launch

pytest.importorskip("tornado", reason="the live view needs tornado")
ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))


def cli(*args, cwd):
    env = {**os.environ, "PYTHONPATH": ROOT + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.Popen([sys.executable, "-m", "blocksim.cli", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("live")
    text = open(os.path.join(ROOT, "diagrams", "msd.yaml")).read()
    # the MSD with a long run, so that Stop comes while it runs
    (folder / "msd.yaml").write_text(text.replace("t_final: 100,", "t_final: 1.0e5,"))
    proc = cli("view", "msd.yaml", "--serve", cwd=folder)
    url = proc.stdout.readline().strip()
    if not url.startswith("http://127.0.0.1:"):
        proc.kill()
        pytest.fail(f"no URL from blocksim view --serve: {url!r} {proc.stderr.read()}")
    yield url, folder
    proc.terminate()
    proc.wait(timeout=30)


def status(url):
    try:
        with urllib.request.urlopen(url) as r:
            return r.status
    except urllib.error.HTTPError as exc:
        return exc.code


def test_token_and_routes(server):
    url, _ = server
    base, token = url.split("/?token=")
    assert status(url) == 200
    assert status(base + "/") == 403
    assert status(f"{base}/?token=x{token}") == 403
    assert status(f"{base}/poll?token=wrong") == 403
    assert status(f"{base}/msd.yaml?token={token}") == 404       # no file is served
    assert status(f"{base}/../../etc/passwd?token={token}") == 404


def test_run_streams_stop_keeps_partial(server, tmp_path):
    url, folder = server
    pw, browser = launch()
    page = Page(browser, url)
    try:
        # a bad value: the command line's one-line message beside the field
        page.page.fill("#p-k", "8*")
        page.page.click("#run")
        page.page.wait_for_function("document.querySelector('[data-error-for=k]').textContent")
        shown = page.js("document.querySelector('[data-error-for=k]').textContent")
        check = cli("check", "msd.yaml", "--set", "k=8*", cwd=folder)
        _, err = check.communicate(timeout=120)
        assert err.strip() == f"blocksim check: error: {shown}"
        # k = 8: rows arrive while it runs (polled every 100 ms), then Stop
        page.page.fill("#p-k", "8")
        page.page.click("#run")
        page.page.wait_for_function("(() => { const l = window.blocksimView.live();"
                                    " return l.running && l.rowPolls >= 3; })()", timeout=120000)
        page.page.click("#stop")
        page.page.wait_for_function("!window.blocksimView.live().running && "
                                    "window.blocksimView.live().summary", timeout=120000)
        summary = page.js("window.blocksimView.live().summary")
        assert summary["partial"] and summary["error"].startswith("interrupted at t = ")
        saved = Result.load(os.path.join(folder, "mass_spring_damper.live.npz"))
        assert saved.partial and saved.t[-1] < 1.0e5
        got = page.js("window.blocksimView.data('x.out')")
        assert np.array_equal(got["t"], saved.t) and np.array_equal(got["y"], saved["x.out"])
        assert "x.out" in page.js("window.blocksimView.plotted()")
        # the rows are the MSD's with k = 8: an independent run to the same time agrees
        t_end = float(saved.t[-1])
        assert t_end > 3.0
        msd = os.path.join(ROOT, "diagrams", "msd.yaml")
        ref8, ref4 = (blocksim.simulate(blocksim.load(msd, {"k": k}), t_final=t_end,
                                        max_step=1.0e5 / 50, output_times=saved.t)
                      for k in (8.0, 4.0))
        assert np.max(np.abs(ref8["x.out"] - saved["x.out"])) < 1e-4      # rtol 1e-6 runs
        assert np.max(np.abs(ref4["x.out"] - saved["x.out"])) > 1e-2
        assert page.errors == []
    finally:
        page.close()
        browser.close()
        pw.stop()
