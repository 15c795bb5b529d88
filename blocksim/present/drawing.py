"""Pictures of diagrams: `draw(diagram, path=None, depth=None)` returns a matplotlib Figure.

drawing_layout.py places boxes and routes wires (in points, so text and boxes agree);
this module renders them: blocks as labelled boxes, wires as arrows from output to input
ports, feedback wires back in lanes below, subsystems as nested boxes with their exported
ports as pills on the edges (a signal read from inside by path leaves through a dashed
pill), or one box each from `depth` on.
"""

from __future__ import annotations

from ..atomic import save_figure
from ..diagram.builders import Diagram
from .drawing_layout import FONT, PAD, PORT_FONT, TITLE, TYPE_FONT, _labelled, _Layout, _width

COLORS = {"wire": "#333333", "feedback": "#b35900", "tap": "#777777",
          "block": "#ffffff", "edge": "#222222", "sub": "#f3f5f8", "closed": "#e3ecf7",
          "pill": "#fff4d6", "type": "#555555"}


def draw(diagram: Diagram, path=None, depth: int | None = None):
    """Draw `diagram`: subsystems open `depth` levels deep (None: all, 0: one box each).

    Saves to `path` (.svg, .png, .pdf) when given; returns the Figure."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    layout = _Layout(diagram, depth, ())
    head = diagram.name + (f" — {diagram.description}" if diagram.description else "")
    margin, top = 18.0, 30.0
    width = max(layout.width, _width(head, 10.5, "bold")) + 2 * margin
    height = layout.height + top + margin
    fig = plt.figure(figsize=(width / 72.0, height / 72.0))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(-margin, width - margin)
    ax.set_ylim(height - top, -top)     # y grows downwards, as laid out
    ax.axis("off")
    ax.text(0, -top / 2, head, fontsize=10.5, fontweight="bold", va="center", ha="left")
    if not layout.nodes:
        ax.text(0, 10, "(empty diagram)", fontsize=FONT, style="italic", va="center")
    _render(ax, layout, 0.0, 0.0)
    if path is not None:
        save_figure(fig, path, dpi=150)
    return fig


def _render(ax, layout: _Layout, ox, oy):
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    for n in layout.nodes.values():
        if n.kind == "open":
            ax.add_patch(FancyBboxPatch((ox + n.x, oy + n.y), n.w, n.h,
                                        boxstyle="round,pad=0,rounding_size=6",
                                        fc=COLORS["sub"], ec="#8a94a6", lw=0.9, zorder=1))
            ax.text(ox + n.x + 7, oy + n.y + TITLE / 2, n.label, fontsize=FONT,
                    fontweight="bold", va="center", ha="left", zorder=5)
            ax.text(ox + n.x + n.w - 7, oy + n.y + TITLE / 2, n.type_label, fontsize=TYPE_FONT,
                    style="italic", color=COLORS["type"], va="center", ha="right", zorder=5)
            for off in n.in_off.values():      # stubs from the box edge to the pills
                ax.plot([ox + n.x, ox + n.x + PAD], [oy + n.y + off] * 2, color=COLORS["wire"],
                        lw=0.9, zorder=2)
            for p, off in n.out_off.items():
                ax.plot([ox + n.x + n.w - PAD, ox + n.x + n.w], [oy + n.y + off] * 2,
                        color=COLORS["wire"], lw=0.9, zorder=2,
                        ls=(0, (3, 2)) if n.inner.nodes["<" + p].dashed else "-")
            _render(ax, n.inner, ox + n.x + PAD, oy + n.y + TITLE)
    for pts, style in layout.wires:
        xs = [ox + p[0] for p in pts]
        ys = [oy + p[1] for p in pts]
        color = COLORS[style]
        z = 1.5 if style == "tap" else 2      # a solid wire sharing a port stays on top
        ax.plot(xs[:-1], ys[:-1], color=color, lw=0.9, zorder=z,
                ls=(0, (3, 2)) if style == "tap" else "-", solid_capstyle="butt")
        ax.add_patch(FancyArrowPatch((xs[-2], ys[-2]), (xs[-1], ys[-1]), arrowstyle="-|>",
                                     mutation_scale=7, color=color, lw=0.9, zorder=z,
                                     shrinkA=0, shrinkB=0,
                                     linestyle="--" if style == "tap" else "-"))
    for x, y in layout.dots:
        ax.plot([ox + x], [oy + y], "o", ms=2.6, color=COLORS["wire"], zorder=3)
    for n in layout.nodes.values():
        if n.kind in ("block", "closed"):
            _box(ax, n, ox, oy, FancyBboxPatch)
        elif n.kind in ("inport", "outport"):
            ax.add_patch(FancyBboxPatch((ox + n.x, oy + n.y), n.w, n.h,
                                        boxstyle="round,pad=0,rounding_size=6.5",
                                        fc="#ffffff" if n.dashed else COLORS["pill"],
                                        ec="#777777" if n.dashed else "#a08a4a", lw=0.8,
                                        ls="--" if n.dashed else "-", zorder=4))
            ax.text(ox + n.x + n.w / 2, oy + n.y + n.h / 2, n.label, fontsize=PORT_FONT,
                    va="center", ha="center", zorder=5)


def _box(ax, n, ox, oy, patch):
    x, y = ox + n.x, oy + n.y
    closed = n.kind == "closed"
    ax.add_patch(patch((x, y), n.w, n.h, boxstyle="round,pad=0,rounding_size=3",
                       fc=COLORS["closed" if closed else "block"], ec=COLORS["edge"],
                       lw=1.6 if closed else 1.0, zorder=4))
    cx, cy = x + n.w / 2, y + n.h / 2
    ax.text(cx, cy - 5, n.label, fontsize=FONT, fontweight="bold", va="center", ha="center",
            zorder=5)
    ax.text(cx, cy + 7, n.type_label, fontsize=TYPE_FONT, style="italic",
            color=COLORS["type"], va="center", ha="center", zorder=5)
    if _labelled(n.inputs):
        for p in n.inputs:
            ax.text(x + 3, y + n.in_off[p], p, fontsize=PORT_FONT, color=COLORS["type"],
                    va="center", ha="left", zorder=5)
    if _labelled(n.outputs, "out"):
        for p in n.outputs:
            ax.text(x + n.w - 3, y + n.out_off[p], p, fontsize=PORT_FONT, color=COLORS["type"],
                    va="center", ha="right", zorder=5)
