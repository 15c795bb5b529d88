"""Diagram pictures: the layout's geometry is checked, not just that a file appears.

For every example diagram: no two boxes overlap; every wire is a chain of horizontal
and vertical pieces from its source's output port to its destination's input port,
ending in an arrow that points right into the box; no wire piece crosses a box;
forward wires never run right to left.
"""

import glob
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

import blocks  # noqa: E402
import blocksim  # noqa: E402
from blocksim import Diagram, Subsystem  # noqa: E402
from blocksim.present.drawing import _Layout, draw  # noqa: E402

DIAGRAMS = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "diagrams"))
EXAMPLES = sorted(glob.glob(os.path.join(DIAGRAMS, "*.yaml")))


def boxes(layout, ox=0.0, oy=0.0, out=None):
    """(key, x0, y0, x1, y1) of every box, nested ones in absolute coordinates."""
    out = [] if out is None else out
    for n in layout.nodes.values():
        if n.kind == "virtual":
            continue
        out.append((n.key, ox + n.x, oy + n.y, ox + n.x + n.w, oy + n.y + n.h, n.kind))
        if n.inner is not None:
            from blocksim.present.drawing import PAD, TITLE
            boxes(n.inner, ox + n.x + PAD, oy + n.y + TITLE, out)
    return out


def levels(layout, ox=0.0, oy=0.0):
    """Each layout level with its offset (wires are drawn per level)."""
    from blocksim.present.drawing import PAD, TITLE
    yield layout, ox, oy
    for n in layout.nodes.values():
        if n.inner is not None:
            yield from levels(n.inner, ox + n.x + PAD, oy + n.y + TITLE)


def crosses(p, q, box, margin=0.5):
    """Does the axis-parallel piece p–q pass through the inside of box?"""
    x0, y0, x1, y1 = box[1] + margin, box[2] + margin, box[3] - margin, box[4] - margin
    if p[1] == q[1]:
        lo, hi = sorted((p[0], q[0]))
        return y0 < p[1] < y1 and lo < x1 and hi > x0
    lo, hi = sorted((p[1], q[1]))
    return x0 < p[0] < x1 and lo < y1 and hi > y0


@pytest.mark.parametrize("path", EXAMPLES, ids=os.path.basename)
@pytest.mark.parametrize("depth", [None, 0])
def test_layout_geometry(path, depth):
    layout = _Layout(blocksim.load(path), depth, ())
    all_boxes = boxes(layout)
    for level, ox, oy in levels(layout):
        own = [(n.key, ox + n.x, oy + n.y, ox + n.x + n.w, oy + n.y + n.h)
               for n in level.nodes.values() if n.kind != "virtual"]
        # boxes of one level never overlap
        for i, a in enumerate(own):
            for b in own[i + 1:]:
                assert a[3] <= b[1] or b[3] <= a[1] or a[4] <= b[2] or b[4] <= a[2], (a, b)
        for (pts, style), edge in zip(level.wires, level.edges):
            pts = [(ox + x, oy + y) for x, y in pts]
            src, dst = level.nodes[edge.src], level.nodes[edge.dst]
            sx, sy = src.out_pos(edge.src_port)
            dx, dy = dst.in_pos(edge.dst_port)
            assert pts[0] == pytest.approx((ox + sx, oy + sy))
            assert pts[-1] == pytest.approx((ox + dx, oy + dy))
            assert pts[-2][1] == pytest.approx(pts[-1][1]) and pts[-2][0] < pts[-1][0]
            for p, q in zip(pts, pts[1:]):
                assert p[0] == pytest.approx(q[0]) or p[1] == pytest.approx(q[1])
                if not edge.feedback:
                    assert q[0] >= p[0] - 1e-9          # forward wires run left to right
                leaf = [b for b in all_boxes if b[5] in ("block", "closed", "inport", "outport")]
                for box in leaf:
                    assert not crosses(p, q, box), (edge.src, edge.dst, p, q, box[0])


def test_feedback_is_found_by_depth_first_search_from_the_sources():
    layout = _Layout(blocksim.load(os.path.join(DIAGRAMS, "msd.yaml")), None, ())
    feedback = {(e.src, e.dst) for e in layout.edges if e.feedback}
    assert feedback == {("c", "sum"), ("k", "sum")}        # the damper and the spring
    layers = {k: n.layer for k, n in layout.nodes.items() if n.kind == "block"}
    assert layers == {"u": 0, "sum": 1, "acc": 2, "v": 3, "x": 4, "c": 4, "k": 5}


def test_depth_opens_or_closes_subsystems_and_taps_leave_through_a_pill():
    d = blocksim.load(os.path.join(DIAGRAMS, "two_lags.yaml"))
    open_ = _Layout(d, None, ())
    assert open_.nodes["lag1"].kind == "open"
    inner = open_.nodes["lag1"].inner
    assert {k for k, n in inner.nodes.items() if n.kind in ("inport", "outport")} == \
        {">u", "<y", "<rate"}                       # 'lag1/rate -> probe' leaves as 'rate'
    assert inner.nodes["<rate"].dashed
    closed = _Layout(d, 0, ())
    assert closed.nodes["lag1"].kind == "closed"
    assert closed.nodes["lag1"].outputs == ["y", "rate"]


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
    one = _Layout(d, 1, ())
    assert one.nodes["box"].kind == "open"
    assert one.nodes["box"].inner.nodes["core"].kind == "closed"
    fig = draw(d, path=tmp_path / "nest.svg")
    svg = (tmp_path / "nest.svg").read_text()
    assert all(f">{word}<" in svg or word in svg for word in ("src", "box", "core", "end"))
    plt.close(fig)


def test_draw_writes_png_and_an_empty_diagram_still_draws(tmp_path):
    fig = draw(blocksim.load(os.path.join(DIAGRAMS, "sampled_p.yaml")), path=tmp_path / "d.png")
    assert (tmp_path / "d.png").read_bytes()[:4] == b"\x89PNG"
    plt.close(fig)
    plt.close(draw(Diagram("nothing"), path=tmp_path / "e.png"))
    assert (tmp_path / "e.png").exists()
