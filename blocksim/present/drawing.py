"""Pictures of diagrams: `draw(diagram, path=None, depth=None)` returns a matplotlib Figure.

The layout is the browser view's: graph.py's ELK graph laid out by the vendored elkjs
(in V8, view/layout.py), so the picture and `blocksim view` place every block alike.
Subsystems open `depth` levels deep as nested boxes with their ports on the edge, or
one box each from `depth` on; wires are ELK's orthogonal routes. This module only
renders: blocks as boxes with their glyphs (view/glyphs.py), wires as arrows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..atomic import save_figure
from ..diagram.builders import Diagram
from .view.graph import NAME_FONT, PORT_FONT, TITLE, LevelGraph, text_width

COLORS = {"wire": "#333333", "tap": "#888888", "block": "#ffffff", "edge": "#222222",
          "sub": "#eef3fa", "sub_edge": "#56657f", "pill": "#fff4d6", "type": "#555555"}
PX = 0.75      # a page px in points (CSS: 96 px = 72 pt)


@dataclass
class Placed:
    """A laid-out diagram in page px from the top left: `boxes` (id, kind, x0, y0, x1,
    y1, open), `wires` (edge id, signal, style, [(x, y), ...]), its `width` and `height`,
    the centre of every port, and graph.py's `info` per node and `edges` per wire."""
    width: float
    height: float
    boxes: list = field(default_factory=list)
    wires: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    ports: dict = field(default_factory=dict)
    edges: dict = field(default_factory=dict)


def place(diagram: Diagram, depth: int | None = None) -> Placed:
    """Lay `diagram` out, subsystems open `depth` levels deep (None: all)."""
    from .view.layout import layout
    graph = LevelGraph(diagram, depth=99 if depth is None else depth)
    graph.elk["layoutOptions"]["elk.json.edgeCoords"] = "ROOT"
    if depth != 0:      # nested levels laid out as one graph (the page shows one level)
        graph.elk["layoutOptions"]["elk.hierarchyHandling"] = "INCLUDE_CHILDREN"
    laid = layout(graph.elk)
    out = Placed(laid.get("width", 0.0), laid.get("height", 0.0), info=graph.info,
                 edges=graph.edge_info)

    def visit(node, ox, oy):
        for child in node.get("children", []):
            x, y = ox + child["x"], oy + child["y"]
            kind = graph.info.get(child["id"], {}).get("kind", "block")
            is_open = "children" in child
            out.boxes.append((child["id"], kind, x, y, x + child["width"],
                              y + child["height"], is_open))
            for p in child.get("ports", []):
                out.ports[p["id"]] = (x + p["x"] + p["width"] / 2, y + p["y"] + p["height"] / 2)
            if is_open:
                visit(child, x, y)
        for e in node.get("edges", []):
            info = graph.edge_info[e["id"]]
            for s in e.get("sections", []):
                pts = [s["startPoint"], *s.get("bendPoints", []), s["endPoint"]]
                out.wires.append((e["id"], info["signal"], info["style"],
                                  [(p["x"], p["y"]) for p in pts]))
    visit(laid, 0.0, 0.0)
    return out


def draw(diagram: Diagram, path=None, depth: int | None = None):
    """Draw `diagram`: subsystems open `depth` levels deep (None: all, 0: one box each).

    Saves to `path` (.svg, .png, .pdf) when given; returns the Figure."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    placed = place(diagram, depth)
    head = diagram.name + (f" — {diagram.description}" if diagram.description else "")
    top = 30.0
    # as wide as the title too (bold: about a tenth wider than text_width's regular)
    width = max(placed.width, 200.0, 1.1 * text_width(head, NAME_FONT) + 24.0)
    height = placed.height + top
    fig = plt.figure(figsize=(width * PX / 72.0, height * PX / 72.0))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, width)
    ax.set_ylim(placed.height, -top)      # y grows downwards, as laid out
    ax.axis("off")
    ax.text(12, -top / 2, head, fontsize=NAME_FONT * PX, fontweight="bold", va="center")
    if not placed.boxes:
        ax.text(12, 12, "(empty diagram)", fontsize=NAME_FONT * PX, style="italic", va="center")
    _render(ax, placed)
    if path is not None:
        save_figure(fig, path, dpi=150)
    return fig


def _render(ax, placed: Placed):
    from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

    for key, kind, x0, y0, x1, y1, is_open in placed.boxes:   # parents before children
        info = placed.info.get(key, {})
        if kind == "subsystem":
            ax.add_patch(FancyBboxPatch((x0, y0), x1 - x0, y1 - y0,
                                        boxstyle="round,pad=0,rounding_size=6",
                                        fc=COLORS["sub"], ec=COLORS["sub_edge"], lw=1.3,
                                        zorder=1 if is_open else 4))
            if is_open:
                ax.text(x0 + 8, y0 + TITLE / 2 + 4, info.get("name", key), fontsize=NAME_FONT * PX,
                        fontweight="bold", va="center", zorder=5)
                ax.text(x1 - 8, y0 + TITLE / 2 + 4, info.get("type", ""),
                        fontsize=PORT_FONT * PX, style="italic", color=COLORS["type"],
                        va="center", ha="right", zorder=5)
            else:
                _face(ax, x0, y0, x1, y1, [(info.get("name", key), "bold"),
                                           (info.get("type", ""), "italic")])
        elif kind in ("inport", "outport"):
            ax.add_patch(FancyBboxPatch((x0, y0), x1 - x0, y1 - y0,
                                        boxstyle="round,pad=0,rounding_size=8",
                                        fc=COLORS["pill"], ec="#a08a4a", lw=0.8, zorder=4))
            ax.text((x0 + x1) / 2, (y0 + y1) / 2, info.get("name", ""),
                    fontsize=PORT_FONT * PX, va="center", ha="center", zorder=5)
        else:
            ax.add_patch(FancyBboxPatch((x0, y0), x1 - x0, y1 - y0,
                                        boxstyle="round,pad=0,rounding_size=3",
                                        fc=COLORS["block"], ec=COLORS["edge"], lw=1.0, zorder=4))
            face = info.get("glyph", {})
            rows = [(info.get("name", key), "bold")]
            if "frac" in face:
                rows += [(face["frac"][0], "normal"), ("", "rule"), (face["frac"][1], "normal")]
            rows += [(t, "normal") for t in face.get("lines", [])] or (
                [] if "frac" in face else [(info.get("type", ""), "italic")])
            _face(ax, x0, y0, x1, y1, rows)
        if kind in ("block", "subsystem"):
            for side, x, ha in (("in", x0 + 4, "left"), ("out", x1 - 4, "right")):
                for port, text in info.get(side, {}).items():
                    pos = placed.ports.get(f"{key}:{side}:{port}")
                    if text and pos and not (kind == "subsystem" and is_open):
                        ax.text(x, pos[1], text, fontsize=PORT_FONT * PX, color=COLORS["type"],
                                va="center", ha=ha, zorder=5)
    for _key, _signal, style, pts in placed.wires:
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        color = COLORS["tap" if style == "tap" else "wire"]
        ls = (0, (3, 2)) if style == "tap" else "-"
        ax.plot(xs[:-1], ys[:-1], color=color, lw=0.9, zorder=3, ls=ls, solid_capstyle="butt")
        ax.add_patch(FancyArrowPatch((xs[-2], ys[-2]), (xs[-1], ys[-1]), arrowstyle="-|>",
                                     mutation_scale=7, color=color, lw=0.9, zorder=3,
                                     shrinkA=0, shrinkB=0))


def _face(ax, x0, y0, x1, y1, rows):
    """Centred rows of text in a box; a 'rule' row is a fraction's bar."""
    pitch = 19.0
    y = (y0 + y1) / 2 - pitch * (len(rows) - 1) / 2
    for text, style in rows:
        if style == "rule":
            ax.plot([x0 + 0.1 * (x1 - x0), x1 - 0.1 * (x1 - x0)], [y, y], color="#222222",
                    lw=0.8, zorder=5)
        else:
            ax.text((x0 + x1) / 2, y, text, fontsize=(NAME_FONT if style == "bold"
                                                      else PORT_FONT) * PX,
                    fontweight="bold" if style == "bold" else "normal",
                    style="italic" if style == "italic" else "normal",
                    color=COLORS["type"] if style == "italic" else "#111111",
                    va="center", ha="center", zorder=5)
        y += pitch
