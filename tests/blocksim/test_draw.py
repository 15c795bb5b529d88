"""Diagram pictures: the layout's geometry is checked, not just that a file appears.

The layout is ELK's (the vendored elkjs in V8), the same as the browser view's. For every
example diagram: boxes are nested or apart, never overlapping; every wire is a chain of
horizontal and vertical pieces from its source's output port to its destination's input
port; no wire piece runs through a block. The flagship's picture keeps a screen's
proportions (at most 2.5:1) and has fewer wire crossings than the layered layout it
replaced (blocksim/present/drawing_layout.py, commit f972ccb: 140 crossings with every
subsystem open, 30 with none, counted by `crossings` below on that layout's wires).
"""

import glob
import os
import struct

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

import blocks  # noqa: E402
import blocksim  # noqa: E402
from blocksim import Diagram, Subsystem  # noqa: E402
from blocksim.present.drawing import draw, place  # noqa: E402

DIAGRAMS = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "diagrams"))
EXAMPLES = sorted(glob.glob(os.path.join(DIAGRAMS, "*.yaml")))
OLD_CROSSINGS = {None: 140, 0: 30}     # drawing_layout.py's hat.yaml picture (see above)


def pieces(pts):
    return list(zip(pts, pts[1:]))


def proper_crossing(a, b):
    """Do an axis-parallel horizontal and vertical piece cross inside both?"""
    (p, q), (r, s) = a, b
    a_flat, b_flat = abs(p[1] - q[1]) <= 0.5, abs(r[1] - s[1]) <= 0.5
    if a_flat == b_flat:
        return False
    if not a_flat:
        (p, q), (r, s) = (r, s), (p, q)
    x0, x1 = sorted((p[0], q[0]))
    y0, y1 = sorted((r[1], s[1]))
    return x0 < r[0] < x1 and y0 < p[1] < y1


def crossings(wires):
    """Crossings between wires of different sources (a fan-out's branches share pieces)."""
    n = 0
    for i, (src_a, pts_a) in enumerate(wires):
        for src_b, pts_b in wires[i + 1:]:
            if src_a != src_b:
                n += sum(proper_crossing(a, b) for a in pieces(pts_a) for b in pieces(pts_b))
    return n


def through(p, q, box, margin=0.5):
    """Does the axis-parallel piece p–q pass through the inside of box (x0, y0, x1, y1)?"""
    x0, y0, x1, y1 = box[0] + margin, box[1] + margin, box[2] - margin, box[3] - margin
    lo_x, hi_x = sorted((p[0], q[0]))
    lo_y, hi_y = sorted((p[1], q[1]))
    return lo_x < x1 and hi_x > x0 and lo_y < y1 and hi_y > y0


@pytest.mark.parametrize("path", EXAMPLES, ids=os.path.basename)
def test_layout_geometry(path):
    placed = place(blocksim.load(path), None)
    boxes = placed.boxes
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            apart = a[4] <= b[2] or b[4] <= a[2] or a[5] <= b[3] or b[5] <= a[3]
            nested = (b[0].startswith(a[0] + "/") or a[0].startswith(b[0] + "/"))
            assert apart or nested, (a[0], b[0])
    leaves = [b[2:6] for b in boxes if not b[6]]
    for key, _signal, _style, pts in placed.wires:
        edge = placed.edges[key]
        assert pts[0] == pytest.approx(placed.ports[edge["source"]], abs=1.0)
        assert pts[-1] == pytest.approx(placed.ports[edge["target"]], abs=1.0)
        for p, q in pieces(pts):
            # within half a px: ELK routes a wire across a subsystem's border on half px
            assert abs(p[0] - q[0]) <= 0.5 or abs(p[1] - q[1]) <= 0.5
            for box in leaves:
                assert not through(p, q, box), (key, p, q, box)


@pytest.mark.parametrize("depth", [None, 0])
def test_flagship_picture_proportions_and_crossings(depth):
    placed = place(blocksim.load(os.path.join(DIAGRAMS, "hat.yaml")), depth)
    # docs/images/hat_diagram.png is the top level (--depth 0), then 4327 x 608 px (7.1:1)
    assert max(placed.width / placed.height, placed.height / placed.width) <= 2.5
    wires = [(placed.edges[k]["source"], pts) for k, _s, _st, pts in placed.wires]
    assert crossings(wires) < OLD_CROSSINGS[depth]


def test_depth_opens_or_closes_subsystems_and_taps_leave_through_a_port():
    d = blocksim.load(os.path.join(DIAGRAMS, "two_lags.yaml"))
    opened = place(d, None)
    kinds = {b[0]: (b[1], b[6]) for b in opened.boxes}
    assert kinds["lag1"] == ("subsystem", True)
    assert {"lag1/err", "lag1/rate", "lag1/state"} <= {b[0] for b in opened.boxes}
    closed = place(d, 0)
    assert {b[0]: (b[1], b[6]) for b in closed.boxes}["lag1"] == ("subsystem", False)
    # 'lag1/rate -> probe' reads inside lag1: a dashed wire from lag1's extra port 'rate'
    assert list(closed.info["lag1"]["out"]) == ["y", "rate"]
    taps = [w for w in closed.wires if w[2] == "tap"]
    assert [placed_src(closed, w) for w in taps] == ["lag1:out:rate"]


def placed_src(placed, wire):
    return placed.edges[wire[0]]["source"]


def test_nested_subsystems_to_a_given_depth(tmp_path):
    inner = Subsystem("inner")
    inner.add("g", blocks.Gain(2.0))
    inner.add_input("u", "g")
    inner.add_output("y", "g")
    outer = Subsystem("outer")
    outer.add("core", inner)
    outer.add_input("u", "core.u")
    outer.add_output("y", "core.y")
    d = Diagram("nest")
    d.add("src", blocks.Constant(1.0))
    d.add("box", outer)
    d.add("end", blocks.Terminator())
    d.connect("src", "box.u")
    d.connect("box.y", "end")
    one = {b[0]: b[6] for b in place(d, 1).boxes}
    assert one == {"src": False, "box": True, "box/core": False, "end": False}
    fig = draw(d, path=tmp_path / "nest.svg")
    svg = (tmp_path / "nest.svg").read_text()
    assert all(word in svg for word in ("src", "box", "core", "end"))
    plt.close(fig)


def test_draw_writes_png_and_an_empty_diagram_still_draws(tmp_path):
    fig = draw(blocksim.load(os.path.join(DIAGRAMS, "sampled_p.yaml")), path=tmp_path / "d.png")
    head = (tmp_path / "d.png").read_bytes()[:24]
    assert head[:4] == b"\x89PNG"
    width, height = struct.unpack(">II", head[16:24])
    placed = place(blocksim.load(os.path.join(DIAGRAMS, "sampled_p.yaml")), None)
    # the picture is the layout at 150 dpi (1 px = 0.75 pt), plus a title band of 30 px
    assert width == pytest.approx(max(placed.width, 200.0) * 0.75 * 150 / 72, abs=2)
    assert height == pytest.approx((placed.height + 30.0) * 0.75 * 150 / 72, abs=2)
    plt.close(fig)
    plt.close(draw(Diagram("nothing"), path=tmp_path / "e.png"))
    assert (tmp_path / "e.png").exists()


def test_a_title_wider_than_the_diagram_widens_the_picture():
    # the title (name — description) is drawn whole: matplotlib's own measure of the
    # rendered text (its window extent) lies inside the figure
    d = blocksim.Diagram("thermostat", description="relay thermostat (modes and zero "
                                                   "crossings), a long description")
    d.add("k", blocks.Constant(value=1.0))
    d.add("out", blocks.Terminator())
    d.connect("k", "out")
    fig = draw(d)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    title = next(t for t in fig.axes[0].texts if t.get_text().startswith("thermostat"))
    extent = title.get_window_extent(renderer)
    assert extent.x1 <= fig.bbox.x1
    assert extent.width > 0.6 * fig.bbox.width   # the picture is as wide as its title
