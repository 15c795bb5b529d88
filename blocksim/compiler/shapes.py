"""Shape inference: every signal's shape from the ports' shape specs, through loops.

1. **Determined shapes first.** An output's spec is a tuple, the name of an input it
   copies, None (its first input's shape; () without inputs) or a callable of the input
   shapes. A callable sees a mapping of the inputs; reading one whose shape is not known
   yet defers it until that input is known. So a shape the parameters fix (a
   StateSpace's output from C) is known before anything around it, and a block is
   revisited only when an input it waits for arrives: linear work.
2. **Guesses only where that stalls**: in a loop whose blocks all wait for each other.
   The stalled blocks' loops (strongly connected components) are taken in data-flow
   order. In each, one output is guessed and propagated: the shape an input port it
   feeds demands, else its rule applied to the inputs known so far (the one entering
   the loop from outside), else the block's own default (an Integrator's scalar x0:
   `shapes.get("in", ())` gives the default only while guessing). A guess that leads to
   a contradiction anywhere (a shape rule that fails, an input of the wrong shape, an
   output that the loop gives another shape) is undone and the next one tried, depth
   first and bounded by `MAX_GUESSES` per loop.
3. **Every block is checked** once all its inputs are known: its outputs re-derived
   equal, its inputs as its ports declare (a tuple, or a callable that raises ShapeError
   to refuse a shape). A failure with no guess active is the diagram's error.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping

import networkx as nx

from ..errors import ParameterError, ShapeError

MAX_GUESSES = 200   # guesses tried per loop before giving up

_RULE_ERRORS = (KeyError, IndexError, TypeError, ValueError, ShapeError, ParameterError)


class _Pending(KeyError):
    """A shape rule read an input whose shape is not known yet (sid None: any of them)."""

    def __init__(self, sid=None):
        super().__init__(sid)
        self.sid = sid


class _Conflict(Exception):
    """A contradiction found while a guess is active: the guess was wrong."""


class _InputShapes(Mapping):
    """The input shapes a block's shape rule sees, by input name.

    Strict (not guessing): reading an unknown input raises _Pending, which defers the
    rule. Guessing: `get` gives its default for an unknown input, and iteration, `len`
    and `in` see only the known ones."""

    __slots__ = ("_inf", "_b", "_guess")

    def __init__(self, inference, b, guess):
        self._inf, self._b, self._guess = inference, b, guess

    def _lookup(self, name):
        """(sid, shape or None), or None when the block has no input `name`."""
        i = self._inf.port_index(self._b).get(name)
        if i is None:
            return None
        sid = self._inf.blocks[self._b].inputs[i]
        return sid, self._inf.shape[sid]

    def __getitem__(self, name):
        found = self._lookup(name)
        if found is None:
            raise KeyError(name)
        if found[1] is None:
            raise _Pending(found[0])
        return found[1]

    def get(self, name, default=None):
        found = self._lookup(name)
        if found is None:
            return default
        if found[1] is None:
            if self._guess:
                return default
            raise _Pending(found[0])
        return found[1]

    def __contains__(self, name):
        found = self._lookup(name)
        if found is None:
            return False
        if found[1] is None and not self._guess:
            raise _Pending(found[0])
        return found[1] is not None

    def _names(self):
        inf, b = self._inf, self._b
        if not self._guess:
            if inf.unknown[b]:
                raise _Pending(None)
            return inf.input_names(b)
        sids = inf.blocks[b].inputs
        return [n for n, sid in zip(inf.input_names(b), sids) if inf.shape[sid] is not None]

    def __iter__(self):
        return iter(self._names())

    def __len__(self):
        return len(self._names())


def infer_shapes(blocks, signals):
    """Set every signal's `shape` and every block's `input_shapes`, or raise ShapeError."""
    inf = _Inference(blocks, signals)
    for cb in blocks:
        inf.push(cb.index)
    inf.run()
    if any(s is None for s in inf.shape):
        inf.resolve_loops()
    for sig in signals:
        sig.shape = inf.shape[sig.id]
    for cb in blocks:
        cb.input_shapes = [inf.shape[sid] for sid in cb.inputs]


class _Inference:
    def __init__(self, blocks, signals):
        self.blocks, self.signals = blocks, signals
        self.shape: list = [None] * len(signals)
        self.readers = [[] for _ in signals]          # sid -> blocks reading it (per port)
        self.unknown = [0] * len(blocks)              # block -> inputs of unknown shape
        for cb in blocks:
            for sid in cb.inputs:
                self.readers[sid].append(cb.index)
                self.unknown[cb.index] += 1
        self.watchers: list = [None] * len(signals)   # sid -> blocks whose rule waits for it
        self.trail: list = []                          # sids in the order they were set
        self.queue: deque = deque()
        self.queued = bytearray(len(blocks))
        self.guessing = False
        self._names: dict = {}
        self._index: dict = {}

    # ---- per-block lookups ------------------------------------------------------------
    def input_names(self, b) -> list:
        names = self._names.get(b)
        if names is None:
            names = self._names[b] = self.blocks[b].block.input_names()
        return names

    def port_index(self, b) -> dict:
        index = self._index.get(b)
        if index is None:
            index = self._index[b] = {n: i for i, n in enumerate(self.input_names(b))}
        return index

    def describe_inputs(self, b) -> dict:
        return dict(zip(self.input_names(b), (self.shape[s] for s in self.blocks[b].inputs)))

    # ---- propagation ------------------------------------------------------------------
    def push(self, b):
        if not self.queued[b]:
            self.queued[b] = 1
            self.queue.append(b)

    def run(self):
        while self.queue:
            b = self.queue.popleft()
            self.queued[b] = 0
            self.settle(b)

    def assign(self, sid, shape):
        self.shape[sid] = shape
        self.trail.append(sid)
        for r in self.readers[sid]:
            self.unknown[r] -= 1
            if not self.unknown[r]:
                self.push(r)
        for b in self.watchers[sid] or ():
            self.push(b)

    def undo(self, mark):
        while len(self.trail) > mark:
            sid = self.trail.pop()
            self.shape[sid] = None
            for r in self.readers[sid]:
                self.unknown[r] += 1
        for b in self.queue:
            self.queued[b] = 0
        self.queue.clear()

    def conflict(self, message):
        raise (_Conflict if self.guessing else ShapeError)(message)

    def settle(self, b):
        """Derive what a block's rules can now; check it once all its inputs are known."""
        cb = self.blocks[b]
        complete = not self.unknown[b]
        view = _InputShapes(self, b, guess=False)
        for port, sid in zip(cb.block.output_ports, cb.outputs):
            have = self.shape[sid]
            if have is not None and not complete:
                continue
            try:
                shape = self.rule(b, port.shape, view)
            except _Pending as pending:
                if pending.sid is not None:
                    if self.watchers[pending.sid] is None:
                        self.watchers[pending.sid] = set()
                    self.watchers[pending.sid].add(b)
                continue
            except (ShapeError, ParameterError) as exc:
                self.conflict(f"block {cb.label}: {exc}")
            except _RULE_ERRORS as exc:
                self.conflict(f"block {cb.label}: the shape of output '{port.name}' cannot be "
                              f"derived from its inputs {self.describe_inputs(b)}: "
                              f"{type(exc).__name__}: {exc}")
            if have is None:
                self.assign(sid, shape)
            elif shape != have:
                self.conflict(f"block {cb.label}: output '{port.name}' would have shape {shape} "
                              f"from its inputs {self.describe_inputs(b)}, but the loop it sits "
                              f"in gave it {have}")
        if complete:
            self.check_inputs(cb)

    def rule(self, b, spec, view) -> tuple:
        if spec is None:
            names = self.input_names(b)
            return view[names[0]] if names else ()
        if isinstance(spec, str):
            return view[spec]
        if callable(spec):
            return tuple(int(n) for n in spec(view))
        return tuple(spec)

    def check_inputs(self, cb):
        for port, sid in zip(cb.block.input_ports, cb.inputs):
            want, got = port.shape, self.shape[sid]
            if want is None:
                continue
            if callable(want):
                try:
                    want(got)
                except (ShapeError, ParameterError) as exc:
                    self.conflict(f"block {cb.label}: {exc}")
            elif tuple(want) != got:
                self.conflict(f"shape mismatch: '{self.signals[sid].name}' has shape {got} but "
                              f"input '{cb.path}.{port.name}' ({cb.type_name}) expects "
                              f"{tuple(want)}")

    # ---- loops ------------------------------------------------------------------------
    def open_outputs(self, b) -> list:
        return [sid for sid in self.blocks[b].outputs if self.shape[sid] is None]

    def resolve_loops(self):
        stalled = [cb.index for cb in self.blocks if self.open_outputs(cb.index)]
        members = set(stalled)
        graph = nx.DiGraph()
        graph.add_nodes_from(stalled)
        for b in stalled:
            for sid in self.open_outputs(b):
                graph.add_edges_from((b, r) for r in self.readers[sid] if r in members)
        cond = nx.condensation(graph)
        groups = {n: sorted(data["members"]) for n, data in cond.nodes(data=True)}
        for node in nx.lexicographical_topological_sort(cond, key=lambda n: groups[n][0]):
            loop = groups[node]
            if not any(self.open_outputs(b) for b in loop):
                continue
            self.budget, self.failure = MAX_GUESSES, None
            self.guessing = True
            solved = self.search(loop)
            self.guessing = False
            if not solved:
                self.report(loop)

    def search(self, loop) -> bool:
        """Depth first: guess one output, propagate, go on; undo a guess that conflicts."""
        open_blocks = [b for b in loop if self.open_outputs(b)]
        if not open_blocks:
            return True
        for sid, shape in self.candidates(open_blocks):
            if self.budget <= 0:
                return False
            self.budget -= 1
            mark = len(self.trail)
            try:
                self.assign(sid, shape)
                self.run()
                if self.search(loop):
                    return True
            except _Conflict as exc:
                if self.failure is None:
                    self.failure = (sid, shape, str(exc))
            self.undo(mark)
        return False

    def candidates(self, open_blocks) -> list:
        """(sid, shape) guesses, best first: a reader's declared shape, the rule on the
        known inputs, the rule on none (the block's default); then declaration order."""
        ranked = []
        for b in open_blocks:
            cb = self.blocks[b]
            some_known = self.unknown[b] < len(cb.inputs)
            view = _InputShapes(self, b, guess=True)
            for p, (port, sid) in enumerate(zip(cb.block.output_ports, cb.outputs)):
                if self.shape[sid] is not None:
                    continue
                for r in self.readers[sid]:
                    rcb = self.blocks[r]
                    for rport, rsid in zip(rcb.block.input_ports, rcb.inputs):
                        if rsid == sid and isinstance(rport.shape, tuple):
                            ranked.append((0, b, p, sid, tuple(rport.shape)))
                try:
                    shape = self.guess_rule(b, port.shape, view)
                except _RULE_ERRORS:
                    continue
                if shape is not None:
                    ranked.append((1 if some_known else 2, b, p, sid, shape))
        ranked.sort(key=lambda r: r[:3])
        seen, result = set(), []
        for *_, sid, shape in ranked:
            if (sid, shape) not in seen:
                seen.add((sid, shape))
                result.append((sid, shape))
        return result

    def guess_rule(self, b, spec, view):
        if spec is None:
            known = list(view)
            return view[known[0]] if known else (None if self.input_names(b) else ())
        if isinstance(spec, str):
            return view.get(spec)
        if callable(spec):
            return tuple(int(n) for n in spec(view))
        return tuple(spec)

    def report(self, loop):
        unknown = [self.signals[sid].name for b in loop for sid in self.open_outputs(b)]
        if self.failure is None:
            raise ShapeError("cannot infer the shape of " + ", ".join(f"'{n}'" for n in unknown)
                             + ": each sits in a loop of blocks that copy their input's shape; "
                             "give one of them an explicit shape (e.g. an initial condition)")
        sid, shape, message = self.failure
        paths = ", ".join(f"'{self.blocks[b].path}'" for b in loop)
        raise ShapeError(f"cannot infer the shapes in the loop through {paths}: no guess fits; "
                         f"taking '{self.signals[sid].name}' as {shape} leads to: {message}. "
                         f"Give one block in the loop an explicit shape (e.g. an initial "
                         f"condition of the right size)")
