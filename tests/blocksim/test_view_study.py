"""A study's page in a real headless Chromium: the member table (every member, the failed
ones marked, sortable), a metric against a swept parameter as box plots where a group
has five members, and a kept member's traces equal to its result file.

The study: the mass-spring-damper over k x c x m with m = 0 failing (1/m), run in-process
(scheduler='synchronous'); expected values are the study's own table (Study.load) and
the kept npz files."""

from __future__ import annotations

import os

import numpy as np
import pytest

import blocksim
from blocksim import Result, Study
from view_browser import Page, launch

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
MSD = os.path.join(ROOT, "diagrams", "msd.yaml")


@pytest.fixture(scope="module")
def study_page(tmp_path_factory):
    folder = str(tmp_path_factory.mktemp("study") / "st")
    blocksim.sweep(MSD, grid={"k": [2.0, 4.0], "c": [0.1, 0.2, 0.3, 0.4, 0.5], "m": [1.0, 0.0]},
                   metrics={"x_max": "max(x.out)"}, t_final=2.0, scheduler="synchronous",
                   out=folder, keep_traces=True, progress=False)
    path = blocksim.view(MSD, study=folder, path=folder + ".html")
    pw, browser = launch()
    page = Page(browser, "file://" + os.path.abspath(path))
    yield page, folder
    page.close()
    browser.close()
    pw.stop()


def test_study_page_members_failures_sorting_boxes_and_traces(study_page):
    page, folder = study_page
    table = Study.load(folder).table
    assert page.js("window.blocksimView.members()") == list(table["member"])
    failed = page.js("Array.from(document.querySelectorAll('#members tr.failed'))"
                     ".map(tr => tr.dataset.member)")
    assert failed == list(table[table["status"] != "ok"]["member"])       # the m = 0 ones
    assert len(failed) == 10
    # sorting by the metric: the ok members in the table's ascending x_max order first
    page.page.click('#members th[data-column="x_max"]')
    ok = table[table["status"] == "ok"].sort_values("x_max", kind="stable")
    assert page.js("window.blocksimView.members()")[:len(ok)] == list(ok["member"])
    # x_max against k: two groups of five ok members, each a box plot
    assert page.js("document.getElementById('param').value") == "k"
    assert page.js("document.getElementById('study-chart').dataset.boxes") == "2"
    assert page.js("document.getElementById('study-chart').dataset.points") == str(len(ok))
    # a kept member's trace is its npz's
    member = ok["member"].iloc[0]
    saved = Result.load(os.path.join(folder, "traces", f"{member}.npz"))
    got = page.js(f"window.blocksimView.data('{member}:x.out')")
    assert np.array_equal(got["t"], saved.t) and np.array_equal(got["y"], saved["x.out"])
    page.page.click(f'#members tr[data-member="{member}"]')
    assert page.js("window.blocksimView.plotted()") == [f"{member}:{saved.names[0]}"]
    assert page.errors == []
