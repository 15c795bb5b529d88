"""compile(): all graph work, once — from a Diagram to a Model.

Flatten subsystems; bind every input to the one output that drives it; infer and
check shapes; resolve inherited sample times; split each block's outputs into output
tasks by feedthrough; sort the tasks (networkx) and report or tear algebraic loops;
lay out the continuous state, the discrete state and the zero-crossing signals.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from ..block import DIRECTIONS, Block
from ..errors import AlgebraicLoopError, DiagramError, SampleTimeError, ShapeError, did_you_mean
from ..diagram.flatten import flatten
from ..options import RunOptions, check_setting
from ..sample_time import CONSTANT, CONTINUOUS, SampleTime
from .contexts import build_contexts, check_loops
from .shapes import infer_shapes


@dataclass
class Signal:
    """One output port's signal: id, 'path.port' name, shape, offset in a logged row."""
    id: int
    name: str
    block: int
    port: int
    shape: tuple = None
    offset: int = 0

    @property
    def size(self) -> int:
        return math.prod(self.shape)


@dataclass
class CompiledBlock:
    """A block as placed in the model: its wiring, shapes, rate and state slices."""
    index: int
    path: str
    block: Block
    origin: str | None = None
    inputs: list = field(default_factory=list)         # signal id per input port
    outputs: list = field(default_factory=list)        # signal id per output port
    input_shapes: list = field(default_factory=list)
    rate: SampleTime = CONTINUOUS
    x_start: int = 0
    x_shape: tuple | None = None
    x0: np.ndarray | None = None
    d_start: int = 0
    d_shape: tuple | None = None
    d0: np.ndarray | None = None
    zc_start: int = 0
    zc_directions: np.ndarray | None = None
    m_start: int = 0
    m_shape: tuple | None = None
    m0: np.ndarray | None = None
    zc_located: bool = True      # False: modes at the instant, crossings unlocated

    @property
    def type_name(self) -> str:
        return type(self.block).__name__

    @property
    def label(self) -> str:
        where = f" at {self.origin}" if self.origin else ""
        return f"'{self.path}' ({self.type_name}{where})"

    @property
    def x_size(self) -> int:
        return 0 if self.x_shape is None else math.prod(self.x_shape)

    @property
    def d_size(self) -> int:
        return 0 if self.d_shape is None else math.prod(self.d_shape)

    @property
    def m_size(self) -> int:
        return 0 if self.m_shape is None else int(np.prod(self.m_shape, dtype=int))

    @property
    def modes_at_instant(self) -> bool:
        """Modes decided at every evaluation (zero crossings off), not held."""
        return self.m_size > 0 and not self.zc_located

    @property
    def zc_size(self) -> int:
        return 0 if self.zc_directions is None else len(self.zc_directions)

    @property
    def has_derivatives(self) -> bool:
        return self.x_size > 0


@dataclass
class Task:
    """An output task: one block's ports computed by one call, and the inputs it reads."""
    index: int
    block: CompiledBlock
    ports: list            # output port indices
    calc: object           # callable (t, u, x, d)
    feedthrough: frozenset  # input port indices read

    @property
    def signals(self) -> list:
        return [self.block.outputs[p] for p in self.ports]

    @property
    def rate(self) -> SampleTime:
        return self.block.rate


@dataclass
class LoopGroup:
    """An algebraic loop torn for solving: its tasks in evaluation order, the torn ones."""
    tasks: list
    torn: list             # tasks whose outputs are unknowns of the root finder

    @property
    def blocks(self) -> list:
        seen = []
        for t in self.tasks:
            if t.block.path not in seen:
                seen.append(t.block.path)
        return seen


def compile_diagram(diagram, algebraic_loops: str | None = None, zero_crossings=None):
    """algebraic_loops, zero_crossings: None for the diagram's `simulation` setting, else
    the run's default (options.py), checked there."""
    from .model import Model
    settings = diagram.simulation
    if algebraic_loops is None:
        algebraic_loops = settings.get("algebraic_loops", RunOptions.algebraic_loops)
    if zero_crossings is None:
        zero_crossings = settings.get("zero_crossings", RunOptions.zero_crossings)
    algebraic_loops = check_setting("algebraic_loops", algebraic_loops)
    zero_crossings = check_setting("zero_crossings", zero_crossings)
    flat = flatten(diagram)
    blocks = [CompiledBlock(i, path, blk, flat.origins.get(path))
              for i, (path, blk) in enumerate(flat.blocks.items())]
    by_path = {cb.path: cb for cb in blocks}
    _check_log_names(blocks)
    signals = _make_signals(blocks)
    _bind_inputs(blocks, by_path, flat.wires, signals)
    infer_shapes(blocks, signals)
    _layout_states(blocks)
    for cb in blocks:
        cb.zc_located = bool(zero_crossings and cb.block.zero_crossings_enabled)
    _resolve_rates(blocks, signals)
    contexts = build_contexts(flat, blocks, signals,   # conditional subsystems
                              lambda forced: _resolve_rates(blocks, signals, forced))
    tasks = _make_tasks(blocks)
    order = _schedule(tasks, signals, algebraic_loops)
    check_loops(contexts, order)
    offset = 0
    for s in signals:
        s.offset = offset
        offset += s.size
    model = Model(diagram, blocks, signals, tasks, order, flat.aliases,
                  zero_crossings=bool(zero_crossings), contexts=contexts)
    for name in diagram.log:   # a Python API's `d.log`; a file's is checked at load
        if name not in model.signal_index:
            raise DiagramError(f"log: no signal '{name}' in diagram '{diagram.name}'."
                               + did_you_mean(name, model.signal_index))
    return model


def _check_log_names(blocks):
    """Refuse two logs (Scopes) under one name in the Result: one would be lost."""
    first = {}
    for cb in blocks:
        for _, name, _ in cb.block.logs:
            name = name or cb.path
            if name in first:
                raise DiagramError(f"two blocks log under the name '{name}': {first[name].label} "
                                   f"and {cb.label}; give each its own name")
            first[name] = cb


def _make_signals(blocks):
    signals = []
    for cb in blocks:
        for p, port in enumerate(cb.block.output_ports):
            sig = Signal(len(signals), f"{cb.path}.{port.name}", cb.index, p)
            cb.outputs.append(sig.id)
            signals.append(sig)
    return signals


def _bind_inputs(blocks, by_path, wires, signals):
    out_index = {}
    for cb in blocks:
        for p, port in enumerate(cb.block.output_ports):
            out_index[(cb.path, port.name)] = cb.outputs[p]
    driver = {}
    for w in wires:
        sid = out_index[(w.src, w.src_port)]
        key = (w.dst, w.dst_port)
        if key in driver and driver[key][0] != sid:
            first = signals[driver[key][0]].name
            where = f"{w.origin}: " if w.origin else ""
            raise DiagramError(f"{where}input '{w.dst}.{w.dst_port}' is driven twice: by "
                               f"'{first}' and by '{signals[sid].name}'")
        driver[key] = (sid, w.origin)
    missing = []
    for cb in blocks:
        cb.inputs = []
        for port in cb.block.input_ports:
            key = (cb.path, port.name)
            if key not in driver:
                where = f" at {cb.origin}" if cb.origin else ""
                missing.append(f"'{cb.path}.{port.name}' ({cb.type_name}{where})")
                cb.inputs.append(None)
            else:
                cb.inputs.append(driver[key][0])
    if missing:
        raise DiagramError("unconnected input" + ("s" if len(missing) > 1 else "") + ": "
                           + ", ".join(missing) + "; connect each input to an output "
                           "(a Constant source where no signal is meant)")


def _state_shape(decl, cb, in_shapes, what):
    if decl.shape is None:
        shape = decl.initial.shape
    elif isinstance(decl.shape, str):
        shape = in_shapes[decl.shape]
    elif callable(decl.shape):
        shape = tuple(decl.shape(in_shapes))
    else:
        shape = tuple(decl.shape)
    try:
        initial = np.broadcast_to(decl.initial, shape).astype(float).copy()
    except ValueError:
        raise ShapeError(f"block {cb.label}: initial {what} of shape {decl.initial.shape} "
                         f"does not fit the state shape {shape}") from None
    return shape, initial


def _layout_states(blocks):
    nx_, nd, nz, nm = 0, 0, 0, 0
    for cb in blocks:
        blk = cb.block
        in_shapes = {p.name: s for p, s in zip(blk.input_ports, cb.input_shapes)}
        if blk.continuous_state is not None:
            cb.x_shape, cb.x0 = _state_shape(blk.continuous_state, cb, in_shapes, "state")
            cb.x_start, nx_ = nx_, nx_ + cb.x_size
            if cb.x_size == 0:
                cb.x_shape = None
        if blk.discrete_state is not None:
            cb.d_shape, cb.d0 = _state_shape(blk.discrete_state, cb, in_shapes, "discrete state")
            cb.d_start, nd = nd, nd + cb.d_size
            if cb.d_size == 0:
                cb.d_shape = None
        if blk.mode_state is not None:
            cb.m_shape, cb.m0 = _state_shape(blk.mode_state, cb, in_shapes, "mode")
            cb.m_start, nm = nm, nm + cb.m_size
            if cb.m_size == 0:
                cb.m_shape = None
        if blk.zero_crossing is not None:
            decl = blk.zero_crossing
            count = decl.count
            if isinstance(count, str):
                count = int(np.prod(in_shapes[count], dtype=int))
            elif callable(count):
                count = int(count(in_shapes))
            dirs = decl.directions
            if callable(dirs):
                dirs = list(dirs(in_shapes))
            if isinstance(dirs, (str, int)):
                dirs = [dirs] * count
            if len(dirs) != count:
                raise DiagramError(f"block {cb.label} declares {count} zero crossings but "
                                   f"{len(dirs)} directions")
            try:
                cb.zc_directions = np.array([DIRECTIONS[d] for d in dirs], dtype=int)
            except KeyError as exc:
                raise DiagramError(f"block {cb.label}: zero-crossing direction {exc} is not "
                                   f"'rising', 'falling' or 'either'") from None
            cb.zc_start, nz = nz, nz + count


def _resolve_rates(blocks, signals, forced=None):
    """Each block's sample time; inherited ones from their sources (work list: a block is
    revisited when a source resolves, so the work is linear in the wiring). `forced`:
    block index -> the rate it takes whatever it declares (contexts.py's)."""
    resolved = {}
    forced = forced or {}
    for cb in blocks:
        st = forced.get(cb.index, cb.block.declared_rate)
        if cb.x_size and not st.is_continuous:
            raise SampleTimeError(f"block {cb.label} has a continuous state but sample time {st}")
        if not st.is_inherited:
            resolved[cb.index] = st
        elif not cb.inputs:
            resolved[cb.index] = CONTINUOUS
    readers = [[] for _ in blocks]
    for cb in blocks:
        for sid in cb.inputs:
            readers[signals[sid].block].append(cb.index)
    work = deque(r for b in resolved for r in readers[b])
    while work:
        cb = blocks[work.popleft()]
        if cb.index in resolved:
            continue
        sources = [resolved.get(signals[sid].block) for sid in cb.inputs]
        if any(s is not None and s.is_continuous for s in sources):
            rate = CONTINUOUS
        elif all(s is not None for s in sources):
            discrete = {s for s in sources if s.is_discrete}
            if not discrete:
                rate = CONSTANT
            elif len(discrete) == 1:
                rate = discrete.pop()
            else:
                rate = CONTINUOUS   # mixed rates: re-evaluate every step
        else:
            continue
        resolved[cb.index] = rate
        work.extend(readers[cb.index])
    for cb in blocks:
        cb.rate = resolved.get(cb.index, CONTINUOUS)
        if cb.block.has_update() and cb.rate.is_constant:
            cb.rate = CONTINUOUS   # a block with memory must be updated


def _feedthrough(port, blk) -> frozenset:
    names = blk.input_names()
    if port.feedthrough is True:
        return frozenset(range(len(names)))
    if not port.feedthrough:
        return frozenset()
    idx = []
    for name in port.feedthrough:
        if name not in names:
            raise DiagramError(f"{type(blk).__name__}: output '{port.name}' declares "
                               f"feedthrough from unknown input '{name}'")
        idx.append(names.index(name))
    return frozenset(idx)


def _make_tasks(blocks):
    tasks = []
    for cb in blocks:
        ports = cb.block.output_ports
        # kernels the input shapes choose (contract point 11): "outputs", or a port's own
        shaped = cb.block.shape_kernels(tuple(cb.input_shapes))
        calcs = [shaped.get(port.name, port.calc) for port in ports]
        default = [p for p, calc in enumerate(calcs) if calc is None]
        if default:
            ft = frozenset().union(*(_feedthrough(ports[p], cb.block) for p in default))
            tasks.append(Task(len(tasks), cb, default, shaped.get("outputs", cb.block.outputs),
                              ft))
        for p, (port, calc) in enumerate(zip(ports, calcs)):
            if calc is not None:
                tasks.append(Task(len(tasks), cb, [p], calc, _feedthrough(port, cb.block)))
    return tasks


def _schedule(tasks, signals, algebraic_loops):
    """Tasks in an order where each one's feedthrough inputs are computed before it."""
    producer = {}
    for task in tasks:
        for sid in task.signals:
            producer[sid] = task.index
    graph = nx.DiGraph()
    graph.add_nodes_from(range(len(tasks)))
    for task in tasks:
        for i in task.feedthrough:
            graph.add_edge(producer[task.block.inputs[i]], task.index)
    loops = [sorted(c) for c in nx.strongly_connected_components(graph)
             if len(c) > 1 or graph.has_edge(next(iter(c)), next(iter(c)))]
    if loops and algebraic_loops == "error":
        described = []
        for comp in sorted(loops):
            names = []
            for i in comp:
                if tasks[i].block.path not in names:
                    names.append(tasks[i].block.path)
            described.append(names)
        text = "; ".join("[" + ", ".join(f"'{n}'" for n in names) + "]" for names in described)
        raise AlgebraicLoopError(
            f"algebraic loop{'s' if len(described) > 1 else ''} through direct-feedthrough "
            f"ports: {text}. Break each loop with a block that has state (Integrator, "
            f"UnitDelay, Memory) or compile with algebraic_loops='solve'", described)
    in_loop = {i for c in loops for i in c}
    cond = nx.condensation(graph, scc=[set(c) for c in loops]
                           + [{i} for i in range(len(tasks)) if i not in in_loop])
    members = cond.graph["mapping"]
    groups = {}
    for task_index, node in members.items():
        groups.setdefault(node, []).append(task_index)
    order = []
    for node in nx.lexicographical_topological_sort(cond, key=lambda n: min(groups[n])):
        idx = sorted(groups[node])
        if len(idx) == 1 and not graph.has_edge(idx[0], idx[0]):
            order.append(tasks[idx[0]])
        else:
            order.append(_tear(graph.subgraph(idx).copy(), tasks))
    return order


def _tear(sub: nx.DiGraph, tasks) -> LoopGroup:
    """Tear tasks (their outputs become unknowns) until the loop is acyclic.

    Greedy: the task with the most loop edges first. The group evaluates the untorn
    tasks in order with the torn outputs guessed, then the torn tasks, whose fresh
    outputs must equal the guess.
    """
    torn = []
    g = sub.copy()
    while not nx.is_directed_acyclic_graph(g):
        cyc = [n for c in nx.strongly_connected_components(g)
               if len(c) > 1 or g.has_edge(next(iter(c)), next(iter(c))) for n in c]
        best = max(cyc, key=lambda n: (g.in_degree(n) + g.out_degree(n), -n))
        torn.append(best)
        g.remove_edges_from(list(g.out_edges(best)))
    ordered = [n for n in nx.lexicographical_topological_sort(g, key=lambda n: n) if n not in torn]
    return LoopGroup([tasks[i] for i in ordered + torn], [tasks[i] for i in torn])
