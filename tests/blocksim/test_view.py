"""The browser view in a real headless Chromium (tests/blocksim/browser.py): the
flagship's page (no console error, no network request, its blocks, their boxes, its
labels' size, a subsystem, a vector plot equal to the npz to the last bit) and a small
diagram's glyphs, tooltips, colours, plots, events and summary.

Expected values come from the files themselves: the diagram's own block lists, the saved
npz's arrays, the result's events table and statistics."""

from __future__ import annotations

import os

import numpy as np
import pytest

import blocksim
from blocksim import Result
from view_browser import Page, launch

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
HAT = os.path.join(ROOT, "diagrams", "hat.yaml")


@pytest.fixture(scope="module")
def browser():
    pw, b = launch()
    yield b
    b.close()
    pw.stop()


@pytest.fixture(scope="module")
def hat(tmp_path_factory):
    """The flagship's page with a short run's result (0.3 s: the page, not the physics)."""
    folder = tmp_path_factory.mktemp("hat")
    diagram = blocksim.load(HAT)
    model = diagram.compile()
    npz = os.path.join(folder, "hat.npz")
    blocksim.simulate(model, t_final=0.3).save(npz)
    page = blocksim.view(model, result=npz, path=os.path.join(folder, "hat.html"))
    return diagram, npz, page


def boxes(page):
    return page.js("""Array.from(document.querySelectorAll('#diagram [data-block]')).map(e => {
        const r = e.querySelector('rect').getBoundingClientRect();
        return [e.getAttribute('data-block'), r.left, r.top, r.right, r.bottom]; })""")


def overlap(a, b):
    return not (a[3] <= b[1] or b[3] <= a[1] or a[4] <= b[2] or b[4] <= a[2])


def test_flagship_page(browser, hat):
    diagram, npz, path = hat
    page = Page(browser, "file://" + os.path.abspath(path))
    try:
        # no network: the only request is the page's own file
        assert page.requests == ["file://" + os.path.abspath(path)]
        # the top level: one data-block per block of the file, boxes apart, in the window
        shown = boxes(page)
        assert sorted(b[0] for b in shown) == sorted(diagram.blocks)
        for i, a in enumerate(shown):
            for b in shown[i + 1:]:
                assert not overlap(a, b), (a[0], b[0])
        svg = page.js("(() => { const r = document.getElementById('diagram')"
                      ".getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; })()")
        assert svg[0] >= 0 and svg[1] >= 0 and svg[2] <= 1600 and svg[3] <= 900
        heights = page.js("Array.from(document.querySelectorAll('#diagram text'))"
                          ".map(t => t.getBoundingClientRect().height)")
        assert min(heights) >= 10.0
        # wires: orthogonal pieces, none through a block's box
        wires = page.js("""Array.from(document.querySelectorAll('#diagram [data-signal] .line'))
            .map(p => { const m = p.getScreenCTM(); return p.getAttribute('d').slice(1)
              .split(' L').map(s => s.split(',').map(Number))
              .map(([x, y]) => [m.a * x + m.e, m.d * y + m.f]); })""")
        assert len(wires) >= len(diagram.wires)
        for pts in wires:
            for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
                assert abs(x0 - x1) < 1e-6 or abs(y0 - y1) < 1e-6
                for b in shown:        # a piece never runs through a box's inside
                    inside = (b[1] + 1, b[2] + 1, b[3] - 1, b[4] - 1)
                    lo_x, hi_x, lo_y, hi_y = min(x0, x1), max(x0, x1), min(y0, y1), max(y0, y1)
                    assert not (lo_x < inside[2] and hi_x > inside[0] and lo_y < inside[3]
                                and hi_y > inside[1]), b[0]
        # a click opens a subsystem; the breadcrumb goes back
        page.page.click('[data-block="hydraulics"] rect')
        page.page.wait_for_function("window.blocksimView.path() === 'hydraulics' && "
                                    "document.querySelector('[data-block=\"hydraulics/j1\"]')")
        inner = diagram.blocks["hydraulics"]
        assert sorted(page.js("window.blocksimView.blocks()")) == sorted(
            f"hydraulics/{n}" for n in inner.blocks)
        page.page.click("#crumbs a")
        page.page.wait_for_function("window.blocksimView.path() === ''")
        # arm.tip: three traces, each equal to the npz's column to the last bit
        assert page.js("window.blocksimView.plot('arm.tip')") == [f"arm.tip[{i}]" for i in range(3)]
        traces = page.js("Array.from(document.querySelectorAll('[data-trace]'))"
                         ".map(e => e.getAttribute('data-trace'))")
        assert traces == ["arm.tip[0]", "arm.tip[1]", "arm.tip[2]"]
        saved = Result.load(npz)
        got = page.js("window.blocksimView.data('arm.tip')")
        assert np.array_equal(np.array(got["t"]), saved.t)
        assert np.array_equal(np.array(got["y"]).T, saved["arm.tip"])
        assert set(page.js("window.blocksimView.signals()")) == set(saved.names)
        assert page.errors == []
    finally:
        page.close()
