"""The view's diagram and plots on small diagrams, in a real headless Chromium: the
glyphs (a Sum's signs, a Gain's value, 1/s, a transfer function's fraction, a
Saturation's limits, a Step's step), a tooltip's type, parameters, units and docstring,
sample-time colours and their legend, wires that plot on click and overlay on shift-click,
the box-zoom and its reset, the signal search, event markers and the run's summary.

Expected values are the diagrams' own parameters, the blocks' declared units and
docstrings, and the saved result's arrays, events and statistics."""

from __future__ import annotations

import os

import numpy as np
import pytest

import blocks
import blocksim
from blocksim import Diagram, Result
from blocksim.present.view.page_data import CONSTANT_COLOUR, RATE_COLOURS
from view_browser import Page, launch

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))


@pytest.fixture(scope="module")
def browser():
    pw, b = launch()
    yield b
    b.close()
    pw.stop()


def mixed():
    """sampled_p (a discrete rate, Sums, Gains, an Integrator), the bouncing ball (events)
    and a Step -> transfer function -> Saturation chain, side by side in one diagram: one
    page load for the whole module (loading elkjs costs seconds)."""
    d = Diagram("mixed", "three small diagrams side by side")
    for name in ("sampled_p", "bouncing_ball"):
        part = blocksim.load(os.path.join(ROOT, "diagrams", f"{name}.yaml"))
        for block, item in part.blocks.items():
            d.add(block, item)
        for w in part.wires:
            d.connect(w.src if w.src_port is None else f"{w.src}.{w.src_port}",
                      w.dst if w.dst_port is None else f"{w.dst}.{w.dst_port}")
    d.add("u", blocks.Step(step_time=1.0, initial=0.0, final=2.0))
    d.add("g", blocks.TransferFunction(num=[3.0], den=[1.0, 2.0, 1.0]))
    d.add("s", blocks.Saturation(upper=0.5, lower=-0.25))
    d.connect("u", "g")
    d.connect("g", "s")
    d.log = ["y.out", "kp.out", "err.out", "position.out", "velocity.out", "s.out"]
    return d


@pytest.fixture(scope="module")
def page(browser, tmp_path_factory):
    folder = tmp_path_factory.mktemp("mixed")
    d = mixed()
    npz = str(folder / "r.npz")
    blocksim.simulate(d, t_final=4.0, rtol=1e-8, atol=1e-10, max_step=0.02).save(npz)
    path = blocksim.view(d, result=npz, path=str(folder / "page.html"))
    p = Page(browser, "file://" + os.path.abspath(path))
    p.saved = Result.load(npz)
    yield p
    p.close()


@pytest.fixture
def fresh(page):
    page.js("window.blocksimView._state.plotted = []; window.blocksimView._renderPlot()")
    page.page.fill("#search", "")
    return page


def texts(page, block):
    return page.js(f"Array.from(document.querySelectorAll('[data-block=\"{block}\"] text'))"
                   ".map(t => t.textContent)")


def test_glyphs_tooltip_and_colours(fresh):
    page = fresh
    assert {"+", "-"} <= set(texts(page, "err"))           # signs: "+-"
    assert "1.5" in texts(page, "kp")                      # Kp: 1.5
    assert "1/s" in texts(page, "y")
    # the ZOH at Ts = 0.25 s is the only discrete rate: the fastest colour, in the legend
    stroke = page.js("getComputedStyle(document.querySelector("
                     "'[data-block=\"sample\"] rect')).stroke")
    assert stroke == _rgb(RATE_COLOURS[0])
    assert page.js("getComputedStyle(document.querySelector("
                   "'[data-block=\"ref\"] rect')).stroke") == _rgb(CONSTANT_COLOUR)
    assert "discrete 0.25 s" in page.js("document.getElementById('legend').textContent")
    page.page.hover('[data-block="kp"] rect')
    tip = page.js("document.getElementById('tip').textContent")
    gain = blocks.Gain
    assert "Gain" in tip and gain.description() in tip
    assert "gain1.5" + gain.parameter_specs()["gain"].unit in tip.replace(" ", "")
    assert page.errors == []


def click_wire(page, signal, shift=False):
    """A mouse click on the middle of the wire's first piece, as a user clicks it."""
    x, y = page.js("""s => { const p = document.querySelector(`[data-signal="${s}"] .line`);
        const q = p.getPointAtLength(p.getTotalLength() / 2), m = p.getScreenCTM();
        return [m.a * q.x + m.e, m.d * q.y + m.f]; }""", signal)
    if shift:
        page.page.keyboard.down("Shift")
    page.page.mouse.click(x, y)
    if shift:
        page.page.keyboard.up("Shift")


def _rgb(hex_colour):
    r, g, b = (int(hex_colour[i:i + 2], 16) for i in (1, 3, 5))
    return f"rgb({r}, {g}, {b})"


def test_fraction_limits_and_step(fresh):
    assert texts(fresh, "u")[1:] == ["0 → 2", "at 1 s"]
    assert texts(fresh, "g")[1:] == ["3", "s² + 2s + 1"]
    assert texts(fresh, "s")[1:] == ["[-0.25, 0.5]"]


def test_plots_overlay_zoom_search_summary(fresh):
    page, saved = fresh, fresh.saved
    click_wire(page, "kp.out")
    assert page.js("window.blocksimView.plotted()") == ["kp.out"]
    click_wire(page, "err.out", shift=True)
    assert page.js("window.blocksimView.plotted()") == ["kp.out", "err.out"]
    assert page.js("Array.from(document.querySelectorAll('[data-trace]'))"
                   ".map(e => e.getAttribute('data-trace'))") == ["kp.out", "err.out"]
    got = page.js("window.blocksimView.data('kp.out')")
    assert np.array_equal(got["y"], saved["kp.out"]) and np.array_equal(got["t"], saved.t)
    # box-zoom on the middle of the plot, double-click back to the whole run
    box = page.page.locator("#plot .u-over").bounding_box()
    x0, y0 = box["x"] + box["width"] * 0.3, box["y"] + box["height"] * 0.2
    page.page.mouse.move(x0, y0)
    page.page.mouse.down()
    page.page.mouse.move(x0 + box["width"] * 0.3, y0 + box["height"] * 0.5, steps=5)
    page.page.mouse.up()
    zoomed = page.js("[window.blocksimView._state.plot.scales.x.min,"
                     " window.blocksimView._state.plot.scales.x.max]")
    assert saved.t[0] < zoomed[0] < zoomed[1] < saved.t[-1]
    page.page.dblclick("#plot .u-over")
    reset = page.js("[window.blocksimView._state.plot.scales.x.min,"
                    " window.blocksimView._state.plot.scales.x.max]")
    assert reset == [saved.t[0], saved.t[-1]]
    # the list names every logged signal with its unit; the search narrows it
    names = page.js("Array.from(document.querySelectorAll('#signal-list li'))"
                    ".map(li => li.dataset.name)")
    assert names == saved.names
    page.page.fill("#search", "kp")
    assert page.js("Array.from(document.querySelectorAll('#signal-list li'))"
                   ".filter(li => !li.hidden).map(li => li.dataset.name)") == ["kp.out"]
    summary = page.js("document.getElementById('summary').textContent")
    s = saved.stats
    assert f"solver {s['solver']}" in summary
    assert f"{s['steps']} steps, {s['rhs_evaluations']} RHS evaluations" in summary
    assert page.errors == []


def test_event_markers(fresh):
    page, saved = fresh, fresh.saved
    assert len(saved.events) >= 2        # the ball lands at sqrt(2 h0 / g) = 1.43 s, ...
    page.js("window.blocksimView.plot('position.out')")
    assert page.js("document.getElementById('plot').dataset.events") == str(len(saved.events))
    drawn = page.js("window.blocksimView._data.result.events.map(e => e[0])")
    assert drawn == list(saved.events.time)


def test_page_and_picture_share_the_layout(fresh):
    """`blocksim draw` (elkjs in V8) puts every block where the page (elkjs in Chromium) does."""
    from blocksim.present.drawing import place
    shown = fresh.js("""Object.fromEntries(Array.from(document.querySelectorAll(
        '#diagram [data-block]')).map(e => [e.getAttribute('data-block'),
        e.getAttribute('transform').match(/[-\\d.]+/g).map(Number)]))""")
    drawn = {b[0]: [b[2], b[3]] for b in place(mixed(), 0).boxes}
    assert shown == drawn
