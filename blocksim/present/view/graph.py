"""One level of a diagram as an ELK graph (JSON), the one input both the page (elkjs in
the browser) and `blocksim draw` (elkjs in V8, layout.py) lay out, so they agree.

Nodes are blocks, subsystems and, inside a subsystem, its exported ports as pills; every
node's id is the block's path (`hydraulics/j2/valve`), a pill's `<path>/>port` or
`<path>/<port`. Ports are `<node>:in:<port>` and `<node>:out:<port>`, inputs on the west
side, outputs on the east, in their declared order. A wire is an edge; its `signal` is
the source port it carries, `<block path>.<port>` as the user names it (a subsystem's
exported output keeps the subsystem's name). With `depth` > 0 subsystems are nested
compound nodes whose exported ports are the compound's own ports (the picture).

Sizes are in px at the page's scale 1; the fonts are the page's (view.css).
"""

from __future__ import annotations

import os

from ...diagram.builders import Diagram, Subsystem, split_endpoint
from ...errors import DiagramError, did_you_mean
from .glyphs import glyph, port_labels

NAME_FONT, GLYPH_FONT, PORT_FONT = 15.0, 15.0, 14.0     # px, as view.css draws them
CHAR = 0.6                  # a character's width in em (the page's sans-serif, measured)
PORT_PITCH = 22.0           # px between ports on a side
TITLE = 26.0                # a compound node's title band, px

LAYOUT_OPTIONS = {
    "elk.algorithm": "layered",
    "elk.direction": "RIGHT",
    "elk.edgeRouting": "ORTHOGONAL",
    "elk.spacing.nodeNode": "22",
    "elk.layered.spacing.nodeNodeBetweenLayers": "32",
    "elk.spacing.edgeNode": "14",
    "elk.spacing.edgeEdge": "10",
    "elk.layered.spacing.edgeNodeBetweenLayers": "14",
    "elk.layered.spacing.edgeEdgeBetweenLayers": "10",
    "elk.layered.crossingMinimization.strategy": "LAYER_SWEEP",
    "elk.layered.nodePlacement.strategy": "NETWORK_SIMPLEX",
    "elk.layered.feedbackEdges": "true",
    "elk.layered.considerModelOrder.strategy": "NODES_AND_EDGES",
    "elk.layered.thoroughness": "7",
    "elk.randomSeed": "1",
    "elk.padding": "[top=16,left=16,bottom=16,right=16]",
}
# a long chain folds into rows so a big level keeps a screen's proportions
WRAP_FROM = 12
WRAPPING = {"elk.layered.wrapping.strategy": "MULTI_EDGE", "elk.aspectRatio": "1.0",
            "elk.layered.wrapping.cutting.strategy": "ARD",
            "elk.layered.wrapping.additionalEdgeSpacing": "14"}


def text_width(text: str, font: float) -> float:
    return CHAR * font * len(text)


def _labelled(ports, trivial):
    """Port names are shown unless the box has just one, called 'in' or 'out'."""
    return not (len(ports) == 1 and ports[0] == trivial)


class LevelGraph:
    """The ELK graph of `diagram` seen at `prefix` ('' at the top, else 'sub/'),
    subsystems open `depth` levels deep (the page shows one level, depth 0); `info` (per
    node: kind, name, glyph, port labels) and `edge_info` (per wire: signal, style,
    source and target port) describe each element for the page and the picture."""

    def __init__(self, diagram: Diagram, prefix: str = "", depth: int = 0, wrap: bool = True):
        self.diagram, self.prefix = diagram, prefix
        self.info: dict[str, dict] = {}      # node id -> what the page shows
        self.edge_info: dict[str, dict] = {}
        self._n_edges = 0
        self.elk = {"id": prefix.rstrip("/") or "root",
                    "layoutOptions": dict(LAYOUT_OPTIONS), "children": [], "edges": []}
        self._fill(self.elk, diagram, prefix, depth, top=True)
        if wrap and len(self.elk["children"]) > WRAP_FROM:
            self.elk["layoutOptions"].update(WRAPPING)

    # -- nodes
    def _fill(self, container, diagram, prefix, depth, top):
        taps = _taps(diagram, prefix)
        if top and isinstance(diagram, Subsystem):   # (a control port: a pill that feeds no wire)
            for port in list(diagram.exported_inputs) + diagram.control_ports():
                container["children"].append(self._pill(prefix + ">" + port, port, "inport"))
        for name, item in diagram.blocks.items():
            path = prefix + name
            if isinstance(item, Subsystem):
                container["children"].append(
                    self._subsystem(path, name, item, taps.get(name, []), depth))
            else:
                container["children"].append(self._block(path, name, item))
        if top and isinstance(diagram, Subsystem):
            for port in diagram.exported_outputs:
                container["children"].append(self._pill(prefix + "<" + port, port, "outport"))
        for w in diagram.wires:
            src = w.src if w.src_port is None else f"{w.src}.{w.src_port}"
            self._edge(container, self._source(diagram, prefix, src),
                       self._target(diagram, prefix, w.dst, w.dst_port),
                       "tap" if "/" in w.src else "wire", prefix)
        if isinstance(diagram, Subsystem):
            pill = top
            for port, dsts in diagram.exported_inputs.items():
                src = (f"{prefix}>{port}:out:out" if pill else
                       f"{prefix.rstrip('/')}:in:{port}")
                for d in dsts:
                    self._edge(container, (src, f"{prefix.rstrip('/')}.{port}", "in"),
                               self._target(diagram, prefix, *split_endpoint(d)), "wire", prefix)
            for port, text in diagram.exported_outputs.items():
                dst = (f"{prefix}<{port}:in:in" if pill else
                       f"{prefix.rstrip('/')}:out:{port}")
                self._edge(container, self._source(diagram, prefix, text),
                           (dst, "out"), "wire", prefix)

    def _block(self, path, name, block):
        ins, outs = block.input_names(), block.output_names()
        face = glyph(block)
        signs = port_labels(block)
        show_in = _labelled(ins, "in") and not signs
        show_out = _labelled(outs, "out")
        in_text = {p: signs.get(p, p if show_in else "") for p in ins}
        out_text = {p: (p if show_out else "") for p in outs}
        side = max([text_width(t, PORT_FONT) for t in [*in_text.values(), *out_text.values()]]
                   or [0.0])
        # no glyph: the face shows the type (view.js and drawing.py alike)
        lines = face.get("lines") or ([] if "frac" in face else [type(block).__name__])
        lines = lines + face.get("frac", [])
        middle = max([text_width(name, NAME_FONT)]
                     + [text_width(t, GLYPH_FONT) for t in lines])
        width = max(64.0, middle + 2 * side + (12.0 if side else 0.0) + 20.0)
        rows = 1 + len(lines)
        height = max(44.0, 20.0 * rows + 10.0, PORT_PITCH * max(len(ins), len(outs), 1))
        self.info[path] = {"kind": "block", "name": name, "type": type(block).__name__,
                           "glyph": face, "in": in_text, "out": out_text}
        return self._node(path, width, height, ins, outs)

    def _subsystem(self, path, name, sub, taps, depth):
        ins, outs = sub.input_names(), sub.output_names() + taps
        source = getattr(sub, "source", None)
        caption = os.path.basename(source) if source else "Subsystem"
        if sub.conditions is not None:   # enabled, triggered, ... (diagram/conditional.py)
            caption += f" ({sub.conditions.kind})"
        self.info[path] = {"kind": "subsystem", "name": name, "type": caption,
                           "file": os.path.basename(source) if source else "",
                           "in": {p: p for p in ins}, "out": {p: p for p in outs},
                           "taps": list(taps)}
        if depth > 0:
            node = self._node(path, 0, 0, ins, outs)
            del node["width"], node["height"]
            node["children"], node["edges"] = [], []
            title = text_width(name, NAME_FONT) + text_width(caption, PORT_FONT) + 40.0
            node["layoutOptions"].update({"elk.padding": f"[top={TITLE + 10},left=14,"
                                          "bottom=14,right=14]",
                                          # the title row: its name and its kind side by side
                                          "elk.nodeSize.constraints": "MINIMUM_SIZE",
                                          "elk.nodeSize.minimum": f"({round(title)}, 0)"})
            self.info[path]["open"] = True
            self._fill(node, sub, path + "/", depth - 1, top=False)
            for tap in taps:
                src = self._source(sub, path + "/", tap)
                self._edge(node, src, (f"{path}:out:{tap}", "out"), "tap", path + "/")
            return node
        side = max([text_width(p, PORT_FONT) for p in ins + outs] or [0.0])
        middle = max(text_width(name, NAME_FONT), text_width(caption, PORT_FONT))
        width = max(80.0, middle + 2 * side + 32.0)
        height = max(50.0, PORT_PITCH * (max(len(ins), len(outs)) + 1))
        return self._node(path, width, height, ins, outs)

    def _pill(self, key, label, kind):
        self.info[key] = {"kind": kind, "name": label}
        width = text_width(label, PORT_FONT) + 22.0
        ins, outs = (["in"], []) if kind == "outport" else ([], ["out"])
        node = self._node(key, width, 24.0, ins, outs)
        node["layoutOptions"]["elk.layered.layering.layerConstraint"] = (
            "FIRST" if kind == "inport" else "LAST")
        return node

    def _node(self, key, width, height, ins, outs):
        ports = [{"id": f"{key}:in:{p}", "width": 1, "height": 1,
                  "layoutOptions": {"elk.port.side": "WEST", "elk.port.index": str(i)}}
                 for i, p in enumerate(reversed(ins))]
        ports += [{"id": f"{key}:out:{p}", "width": 1, "height": 1,
                   "layoutOptions": {"elk.port.side": "EAST", "elk.port.index": str(i)}}
                  for i, p in enumerate(outs)]
        return {"id": key, "width": round(width), "height": round(height), "ports": ports,
                "layoutOptions": {"elk.portConstraints": "FIXED_ORDER",
                                  "elk.portAlignment.default": "DISTRIBUTED"}}

    # -- wires
    def _edge(self, container, src, dst, style, prefix):
        port_id, signal, _ = src
        key = f"e{self._n_edges}"
        self._n_edges += 1
        container["edges"].append({"id": key, "sources": [port_id], "targets": [dst[0]]})
        self.edge_info[key] = {"signal": signal, "style": style, "source": port_id,
                               "target": dst[0]}

    def _source(self, diagram, prefix, text):
        """(port id, signal name, port) of output `text` written inside `prefix`."""
        name, port = split_endpoint(text)
        if "/" in name:                  # read from inside a subsystem: its tap port
            head, rest = text.split("/", 1)
            self._item(diagram, head)
            return f"{prefix}{head}:out:{rest}", prefix + text, rest
        item = self._item(diagram, name)
        port = _port(item, port, "out", prefix + name)
        return f"{prefix}{name}:out:{port}", f"{prefix}{name}.{port}", port

    def _target(self, diagram, prefix, name, port):
        item = self._item(diagram, name)
        port = _port(item, port, "in", prefix + name)
        return f"{prefix}{name}:in:{port}", port

    def _item(self, diagram, name):
        if name not in diagram.blocks:
            raise DiagramError(f"cannot lay out diagram '{diagram.name}': a wire names the "
                               f"unknown block '{name}'." + did_you_mean(name, diagram.blocks))
        return diagram.blocks[name]


def _port(item, port, side, path):
    ports = item.output_names() if side == "out" else item.input_names()
    if port is None and len(ports) == 1:
        return ports[0]
    if port not in ports:
        raise DiagramError(f"cannot lay out block '{path}': it has no {side}put {port!r}."
                           + did_you_mean(str(port), ports))
    return port


def _taps(diagram, prefix):
    """{subsystem: [inner 'block.port' read from outside by path]} at this level."""
    sources = [w.src if w.src_port is None else f"{w.src}.{w.src_port}" for w in diagram.wires]
    if isinstance(diagram, Subsystem):
        sources += list(diagram.exported_outputs.values())
    taps: dict[str, list] = {}
    for text in sources:
        name = split_endpoint(text)[0]
        if "/" in name:
            head, rest = text.split("/", 1)
            if rest not in taps.setdefault(head, []):
                taps[head].append(rest)
    return taps
