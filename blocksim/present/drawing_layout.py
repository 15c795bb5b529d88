"""Layout of a diagram picture (a small Sugiyama scheme), in points; drawing.py renders it.

Feedback wires are the back edges of a depth-first search from the sources; the rest is
layered left to right by topological generations (networkx); a wire spanning several
layers passes through a virtual point in each, so no wire runs through a box; each layer
is ordered by the barycentre heuristic and placed vertically by isotonic regression
towards its neighbours' port heights, so chains come out straight. Vertical runs sit in
per-gap channels; feedback wires run back in lanes below the blocks.
"""

from __future__ import annotations

import os

import networkx as nx

from ..diagram.builders import Diagram, Subsystem, split_endpoint
from ..errors import DiagramError, did_you_mean

FONT, TYPE_FONT, PORT_FONT = 9.0, 7.5, 6.5     # pt
PORT_PITCH = 15.0       # vertical distance of ports on a box
GAP_REAL, GAP_VIRTUAL = 20.0, 8.0              # between boxes / next to a wire's virtual point
CHANNEL, GAP_MIN = 9.0, 34.0                   # channel pitch, narrowest gap between layers
LANE = 13.0             # pitch of the feedback lanes below
PAD, TITLE = 12.0, 20.0                        # inner margins of an open subsystem


class _Node:
    """A box (block, subsystem, pill) or a wire's virtual point in one layer."""

    def __init__(self, key, kind, label="", type_label="", inputs=(), outputs=(), inner=None,
                 dashed=False):
        self.key, self.kind, self.label, self.type_label = key, kind, label, type_label
        self.inputs, self.outputs = list(inputs), list(outputs)
        self.inner, self.dashed = inner, dashed
        self.layer, self.x, self.y = 0, 0.0, 0.0
        self.w, self.h = _size(self)
        self.in_off = self._offsets(self.inputs, "in")
        self.out_off = self._offsets(self.outputs, "out")

    def _offsets(self, ports, side):
        if self.inner is not None:   # an open subsystem: its ports sit at its pills
            prefix = ">" if side == "in" else "<"
            return {p: TITLE + self.inner.nodes[prefix + p].y + self.inner.nodes[prefix + p].h / 2
                    for p in ports}
        return {p: self.h * (i + 1) / (len(ports) + 1) for i, p in enumerate(ports)}

    def in_pos(self, port):
        return self.x, self.y + self.in_off[port]

    def out_pos(self, port):
        return self.x + self.w, self.y + self.out_off[port]


def _size(node):
    if node.kind == "virtual":
        return 0.0, 0.0
    if node.kind in ("inport", "outport"):
        return _width(node.label, PORT_FONT) + 14.0, 13.0
    if node.inner is not None:
        return node.inner.width + 2 * PAD, node.inner.height + TITLE + PAD
    ports_in = max((_width(p, PORT_FONT) for p in node.inputs if _labelled(node.inputs)),
                   default=0.0)
    ports_out = max((_width(p, PORT_FONT) for p in node.outputs
                     if _labelled(node.outputs, "out")), default=0.0)
    text = max(_width(node.label, FONT, "bold"), _width(node.type_label, TYPE_FONT, "italic"))
    width = text + 2 * max(ports_in, ports_out) + 26.0     # the text is centred
    height = max(34.0, PORT_PITCH * (max(len(node.inputs), len(node.outputs)) + 1))
    return max(width, 44.0), height


_widths: dict = {}


def _width(text, size, style="normal"):
    """The width of `text` in points at font `size`, as matplotlib will draw it."""
    key = (text, size, style)
    if key not in _widths:
        from matplotlib.font_manager import FontProperties
        from matplotlib.textpath import TextPath
        prop = FontProperties(size=size, weight="bold" if style == "bold" else "normal",
                              style="italic" if style == "italic" else "normal")
        # drawn text comes out ~6% wider than its outline (hinting, side bearings)
        _widths[key] = 1.08 * TextPath((0, 0), text, prop=prop).get_extents().width if text else 0.0
    return _widths[key]


def _labelled(ports, trivial="in"):
    """Port names are shown unless the box has just one, called 'in' or 'out'."""
    return not (len(ports) == 1 and ports[0] == trivial)


class _Edge:
    def __init__(self, src, src_port, dst, dst_port, style="wire"):
        self.src, self.src_port, self.dst, self.dst_port = src, src_port, dst, dst_port
        self.style = style
        self.feedback = False
        self.route: list = []   # node keys from src to dst, virtual points between


class _Layout:
    """Nodes placed and wires routed for one level of a diagram, in points from (0, 0)."""

    def __init__(self, diagram: Diagram, depth, taps):
        self.diagram = diagram
        self.nodes: dict[str, _Node] = {}
        self.edges: list[_Edge] = []
        self._build(diagram, depth, list(taps))
        self._layer()
        self._order()
        self._place()
        self._route()

    # -- nodes and edges from the diagram
    def _build(self, diagram, depth, taps):
        blocks = diagram.blocks
        inner_taps: dict[str, list] = {}
        sources = [w.src if w.src_port is None else f"{w.src}.{w.src_port}" for w in diagram.wires]
        if isinstance(diagram, Subsystem):
            sources += list(diagram.exported_outputs.values())
        for text in sources + taps:
            name = split_endpoint(text)[0]
            if "/" in name:
                head, rest = text.split("/", 1)
                if rest not in inner_taps.setdefault(head, []):
                    inner_taps[head].append(rest)
        if isinstance(diagram, Subsystem):   # (a control port: a pill that feeds no wire)
            for port in list(diagram.exported_inputs) + diagram.control_ports():
                self.nodes[">" + port] = _Node(">" + port, "inport", port, outputs=["out"])
        for name, item in blocks.items():
            tapped = inner_taps.get(name, [])
            if isinstance(item, Subsystem):
                source = getattr(item, "source", None)
                kind_label = os.path.basename(source) if source else "Subsystem"
                if item.conditions is not None:   # enabled, triggered, ... (conditional.py)
                    kind_label += f" ({item.conditions.kind})"
                if depth is None or depth > 0:
                    inner = _Layout(item, None if depth is None else depth - 1, tapped)
                    node = _Node(name, "open", name, kind_label, item.input_names(),
                                 item.output_names() + tapped, inner)
                else:
                    node = _Node(name, "closed", name, kind_label, item.input_names(),
                                 item.output_names() + tapped)
            else:
                node = _Node(name, "block", name, type(item).__name__, item.input_names(),
                             item.output_names())
            self.nodes[name] = node
        if isinstance(diagram, Subsystem):
            for port in list(diagram.exported_outputs) + taps:
                style = "tap" if port in taps else "wire"
                self.nodes["<" + port] = _Node("<" + port, "outport", port, inputs=["in"],
                                               dashed=style == "tap")
        for w in diagram.wires:
            src = self._source(w.src if w.src_port is None else f"{w.src}.{w.src_port}")
            dst = self._destination(w.dst, w.dst_port)
            self.edges.append(_Edge(*src, *dst, "tap" if "/" in w.src else "wire"))
        if isinstance(diagram, Subsystem):
            for port, dsts in diagram.exported_inputs.items():
                for d in dsts:
                    self.edges.append(_Edge(">" + port, "out",
                                            *self._destination(*split_endpoint(d))))
            for port, src in diagram.exported_outputs.items():
                self.edges.append(_Edge(*self._source(src), "<" + port, "in"))
            for tap in taps:
                self.edges.append(_Edge(*self._source(tap), "<" + tap, "in", "tap"))

    def _item(self, name):
        if name not in self.nodes:
            raise DiagramError(f"cannot draw diagram '{self.diagram.name}': a wire names the "
                               f"unknown block '{name}'." + did_you_mean(name, self.diagram.blocks))
        return self.nodes[name]

    def _source(self, text):
        name, port = split_endpoint(text)
        if "/" in name:                  # read from inside a subsystem: its tap port
            head, rest = text.split("/", 1)
            return head, self._check(self._item(head), rest, "out")
        node = self._item(name)
        return name, self._check(node, port, "out")

    def _destination(self, name, port):
        return name, self._check(self._item(name), port, "in")

    def _check(self, node, port, side):
        ports = node.outputs if side == "out" else node.inputs
        if port is None and len(ports) == 1:
            return ports[0]
        if port not in ports:
            raise DiagramError(f"cannot draw diagram '{self.diagram.name}': block '{node.key}' "
                               f"has no {side}put {port!r}." + did_you_mean(str(port), ports))
        return port

    # -- layers: break feedback, generations, virtual points on long wires
    def _layer(self):
        real = list(self.nodes)
        succ = {k: [] for k in real}
        for i, e in enumerate(self.edges):
            succ[e.src].append((e.dst, i))
        has_pred = {e.dst for e in self.edges}
        roots = [k for k in real if k not in has_pred] + [k for k in real if k in has_pred]
        state = dict.fromkeys(real, 0)      # 0 new, 1 on the stack, 2 done
        for root in roots:
            if state[root]:
                continue
            state[root] = 1
            stack = [(root, iter(succ[root]))]
            while stack:
                node, it = stack[-1]
                for nxt, i in it:
                    if state[nxt] == 1:
                        self.edges[i].feedback = True
                    elif state[nxt] == 0:
                        state[nxt] = 1
                        stack.append((nxt, iter(succ[nxt])))
                        break
                else:
                    state[node] = 2
                    stack.pop()
        dag = nx.DiGraph()
        dag.add_nodes_from(real)
        dag.add_edges_from((e.src, e.dst) for e in self.edges if not e.feedback)
        for depth, generation in enumerate(nx.topological_generations(dag)):
            for k in generation:
                self.nodes[k].layer = depth
        # a source with no inputs sits just before the first block it feeds
        for k in reversed(list(nx.topological_sort(dag))):
            node = self.nodes[k]
            if node.kind != "inport" and not node.inputs and dag.out_degree(k):
                node.layer = min(self.nodes[s].layer for s in dag.successors(k)) - 1
        last = max((n.layer for n in self.nodes.values() if n.kind != "outport"), default=-1)
        for n in self.nodes.values():
            if n.kind == "outport":
                n.layer = last + 1
            elif n.kind == "inport":
                n.layer = 0
        self.n_layers = 1 + max((n.layer for n in self.nodes.values()), default=-1)
        for e in self.edges:
            a, b = self.nodes[e.src].layer, self.nodes[e.dst].layer
            if not e.feedback and b <= a:      # pinned pills can make a forward wire short
                e.feedback = True
            e.route = [e.src]
            if not e.feedback:
                for layer in range(a + 1, b):
                    key = f"~{e.src}.{e.src_port}@{layer}"   # shared by a fan-out
                    if key not in self.nodes:
                        v = _Node(key, "virtual")
                        v.layer = layer
                        self.nodes[key] = v
                    e.route.append(key)
            e.route.append(e.dst)

    def _order(self):
        layers = [[] for _ in range(self.n_layers)]
        for k, n in self.nodes.items():
            layers[n.layer].append(k)
        up, down = {k: [] for k in self.nodes}, {k: [] for k in self.nodes}
        for e in self.edges:
            if not e.feedback:
                for a, b in zip(e.route, e.route[1:]):
                    down[a].append(b)
                    up[b].append(a)
        for sweep in range(8):
            rng = range(1, len(layers)) if sweep % 2 == 0 else range(len(layers) - 2, -1, -1)
            for i in rng:
                ref = layers[i - 1] if sweep % 2 == 0 else layers[i + 1]
                pos = {k: j for j, k in enumerate(ref)}
                links = up if sweep % 2 == 0 else down
                current = {k: j for j, k in enumerate(layers[i])}

                def centre(k, pos=pos, links=links, current=current):   # this sweep's
                    near = [pos[m] for m in links[k] if m in pos]
                    return sum(near) / len(near) if near else current[k]
                layers[i].sort(key=lambda k: (centre(k), current[k]))
        self.layers = layers

    # -- coordinates
    def _place(self):
        # channels: one vertical run per wire source (shared by a fan-out) per gap
        self.channels: dict[int, list] = {g: [] for g in range(-1, self.n_layers)}
        self.feedback = [e for e in self.edges if e.feedback]
        for e in self.edges:
            if e.feedback:
                self._channel(self.nodes[e.src].layer, (e.src, e.src_port))
                self._channel(self.nodes[e.dst].layer - 1, ("fb", id(e)))
            else:
                for i, a in enumerate(e.route[:-1]):
                    self._channel(self.nodes[a].layer, (a, e.src_port) if i == 0 else (a, None))
        x = self._gap(-1)
        self.col_x, self.col_w = [], []
        for i, keys in enumerate(self.layers):
            w = max((self.nodes[k].w for k in keys), default=0.0)
            self.col_x.append(x)
            self.col_w.append(w)
            x += w + (self._gap(i) if i < self.n_layers - 1 or self.channels[i] else 0.0)
        self.width = x
        for i, keys in enumerate(self.layers):
            for k in keys:
                n = self.nodes[k]
                n.x = (self.col_x[i] if n.kind == "inport" else
                       self.col_x[i] + self.col_w[i] - n.w if n.kind == "outport" else
                       self.col_x[i] + (self.col_w[i] - n.w) / 2)
        self._vertical()
        bottom = max((n.y + n.h for n in self.nodes.values()), default=0.0)
        self.lane_y = {id(e): bottom + LANE * (j + 1) for j, e in enumerate(
            sorted(self.feedback, key=lambda e: self.nodes[e.src].layer - self.nodes[e.dst].layer))}
        self.height = bottom + LANE * (len(self.feedback) + (0.5 if self.feedback else 0))

    def _channel(self, gap, key):
        if key not in self.channels[gap]:
            self.channels[gap].append(key)

    def _gap(self, g):
        n = len(self.channels[g])
        if g == -1:
            return CHANNEL * (n + 1) if n else 0.0
        return max(GAP_MIN, CHANNEL * (n + 1) + 8.0)

    def _vertical(self):
        y = 0.0
        for keys in self.layers:            # start: each layer stacked from the top
            for k in keys:
                self.nodes[k].y = y
                y += self.nodes[k].h + GAP_REAL
            y = 0.0
        links = [(e.src_port if a == e.src else None, e.dst_port if b == e.dst else None, a, b)
                 for e in self.edges if not e.feedback for a, b in zip(e.route, e.route[1:])]
        for sweep in range(7):              # ends forward: single-input chains run straight
            forward = sweep % 2 == 0
            order = range(len(self.layers)) if forward else range(len(self.layers) - 1, -1, -1)
            for i in order:
                targets = {}
                for pa, pb, a, b in links:
                    na, nb = self.nodes[a], self.nodes[b]
                    ya = na.y + (na.out_off[pa] if pa else 0.0)
                    yb = nb.y + (nb.in_off[pb] if pb else 0.0)
                    if forward and nb.layer == i:
                        targets.setdefault(b, []).append(ya - (yb - nb.y))
                    elif not forward and na.layer == i:
                        targets.setdefault(a, []).append(yb - (ya - na.y))
                self._fit(self.layers[i], targets)
        top = min((n.y for n in self.nodes.values()), default=0.0)
        for n in self.nodes.values():
            n.y -= top

    def _fit(self, keys, targets):
        """Closest tops to the targets, in order, without overlaps (isotonic regression)."""
        if not keys:
            return
        offsets, o = [], 0.0
        for j, k in enumerate(keys):
            offsets.append(o)
            if j + 1 < len(keys):
                virtual = (self.nodes[k].kind == "virtual"
                           or self.nodes[keys[j + 1]].kind == "virtual")
                o += self.nodes[k].h + (GAP_VIRTUAL if virtual else GAP_REAL)
        want = [(sum(targets[k]) / len(targets[k]) if k in targets else self.nodes[k].y) - off
                for k, off in zip(keys, offsets)]
        # pool adjacent violators, weighted: a wire's virtual point yields to a box
        blocks = []                     # [weighted sum, weight, count]
        for k, w in zip(keys, want):
            weight = 1e-3 if self.nodes[k].kind == "virtual" else 1.0
            blocks.append([w * weight, weight, 1])
            while len(blocks) > 1 and blocks[-2][0] / blocks[-2][1] > blocks[-1][0] / blocks[-1][1]:
                s, wt, c = blocks.pop()
                blocks[-1][0] += s
                blocks[-1][1] += wt
                blocks[-1][2] += c
        j = 0
        for s, wt, c in blocks:
            for _ in range(c):
                self.nodes[keys[j]].y = s / wt + offsets[j]
                j += 1

    # -- wires as polylines
    def _cx(self, gap, key):
        keys = self.channels[gap]
        start = self.col_x[gap] + self.col_w[gap] if gap >= 0 else 0.0
        end = self.col_x[gap + 1] if gap + 1 < self.n_layers else start + self._gap(gap)
        return start + (end - start) * (keys.index(key) + 1) / (len(keys) + 1)

    def _route(self):
        # plan each wire as points and channel jogs, then order each gap's channels, then
        # turn jogs into coordinates
        plans, ends = [], {}               # ends[(gap, key)] = (left y, {right ys})
        fanout: dict = {}
        for e in self.edges:
            src, dst = self.nodes[e.src], self.nodes[e.dst]
            start, end = src.out_pos(e.src_port), dst.in_pos(e.dst_port)
            if e.feedback:
                lane = self.lane_y[id(e)]
                k1, k2 = (src.layer, (e.src, e.src_port)), (dst.layer - 1, ("fb", id(e)))
                ends.setdefault(k1, (start[1], set()))
                ends.setdefault(k2, (lane, set()))[1].add(end[1])
                fanout.setdefault(k1, set()).add((e.dst, e.dst_port))
                plans.append(([start, ("jog", k1, start[1], lane), ("jog", k2, lane, end[1]),
                               end], "feedback" if e.style == "wire" else e.style))
                continue
            plan, y = [start], start[1]
            for i, (a, b) in enumerate(zip(e.route, e.route[1:])):
                na, nb = self.nodes[a], self.nodes[b]
                yb = nb.y if nb.kind == "virtual" else end[1]
                if abs(y - yb) > 1e-9:
                    key = (na.layer, (a, e.src_port) if i == 0 else (a, None))
                    ends.setdefault(key, (y, set()))[1].add(yb)
                    fanout.setdefault(key, set()).add((e.dst, e.dst_port))
                    plan.append(("jog", key, y, yb))
                if nb.kind == "virtual":
                    plan += [(self.col_x[nb.layer], yb),
                             (self.col_x[nb.layer] + self.col_w[nb.layer], yb)]
                y = yb
            plans.append((plan + [end], e.style))
        for gap, keys in self.channels.items():
            self._sort_channels(gap, keys, ends)
        self.wires = []
        for plan, style in plans:
            pts = []
            for item in plan:
                if isinstance(item[0], str):
                    _, (gap, key), ya, yb = item
                    cx = self._cx(gap, key)
                    pts += [(cx, ya), (cx, yb)]
                else:
                    pts.append(item)
            self.wires.append((pts, style))
        self.dots = [(self._cx(gap, key), ends[(gap, key)][0])
                     for (gap, key), targets in fanout.items() if len(targets) > 1]

    def _sort_channels(self, gap, keys, ends):
        """Top-down by the height a run starts at; then a run that starts at the height
        where another ends goes left of it, so their horizontal pieces cannot overlap."""
        def left(k):
            return ends.get((gap, k), (0.0, set()))
        keys.sort(key=lambda k: (left(k)[0], min(left(k)[1], default=0.0)))
        for _ in range(len(keys)):
            moved = False
            for i in range(len(keys)):
                for j in range(i + 1, len(keys)):
                    ya = left(keys[j])[0]
                    if any(abs(ya - yt) < 4.0 for yt in left(keys[i])[1]):
                        keys.insert(i, keys.pop(j))
                        moved = True
                        break
                if moved:
                    break
            if not moved:
                return


# ---- rendering ---------------------------------------------------------------------------
