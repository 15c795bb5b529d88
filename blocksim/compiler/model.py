"""Model: a compiled diagram — sorted tasks, state layout and its generated hot path.

A Model is frozen after compile: a run's discrete/work state, modes, held outputs and
loop guesses live in a Context (`blocksim/compiler/context.py`) made per run by `new_context()`,
and the continuous state vector is passed in by the solver. One Model may serve several
runs at once (threads), each with its own Context.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse as sp

from ..block import Unavailable
from .codegen import generate_crossings, generate_major, generate_minor
from ..errors import BlocksimError, DiagramError, SimulationError, did_you_mean

if TYPE_CHECKING:
    from ..diagram.builders import Diagram
    from ..sample_time import SampleTime
    from .compile import CompiledBlock, LoopGroup, Signal, Task
    from .contexts import ContextPlan
    from .context import Context


@dataclass
class SimState:
    """Everything needed to continue a run: time (s), continuous state, discrete/work
    state, the held outputs of discrete and constant blocks, the modes and the algebraic
    loops' warm starts: a copy of a run's Context (`model.new_context(state)` makes one)."""
    t: float
    x: np.ndarray
    d: np.ndarray
    held: list = field(default_factory=list)
    modes: np.ndarray | None = None
    loop_guesses: dict | None = None   # algebraic loops' last solutions (warm starts)

    def copy(self) -> SimState:
        return SimState(self.t, self.x.copy(), self.d.copy(),
                        [None if v is None else np.array(v, dtype=float) for v in self.held],
                        None if self.modes is None else self.modes.copy(),
                        None if self.loop_guesses is None else
                        {k: np.array(v, dtype=float) for k, v in self.loop_guesses.items()})


class GeneratedCode:
    """The Model's hot path, generated once: each a binder `bind(context) -> function`
    (`blocksim/compiler/codegen.py`); a run's Context binds them to its own state."""

    def __init__(self, model: Model) -> None:
        self.minor = generate_minor(model)
        self.major = generate_major(model)                     # modes held
        self.major_modes = generate_major(model, modes=True)   # modes decided first
        # (signals, dx/dt) in one pass, for fixed-step runs (first stage of the next step)
        self.major_dx = (generate_major(model, derivatives=True, modes=True)
                         if model.n_states else None)
        self.crossings = generate_crossings(model) if model.n_zero_crossings else None
        # with per-call checks, for initialisation and diagnosis
        self.minor_checked = generate_minor(model, checked=True)
        self.major_checked = generate_major(model, checked=True)
        self.major_modes_checked = generate_major(model, checked=True, modes=True)


class Model:
    """The frozen, flat form of a diagram that `simulate` steps. Nothing a run does
    writes to it: a run's state is in its own Context (`new_context()`)."""

    def __init__(self, diagram: Diagram, blocks: list[CompiledBlock], signals: list[Signal],
                 tasks: list[Task], order: list[Task | LoopGroup], aliases: dict[str, str],
                 zero_crossings: bool = True, contexts: ContextPlan | None = None) -> None:
        from .contexts import ContextPlan
        self.diagram = diagram
        # conditional subsystems (contexts.py): the guards of the generated passes
        self.contexts = contexts if contexts is not None else ContextPlan(blocks=blocks)
        self.name = diagram.name
        self.blocks, self.signals, self.tasks, self.order = blocks, signals, tasks, order
        self.aliases = aliases
        self.n_states = sum(cb.x_size for cb in blocks)
        self.n_discrete = sum(cb.d_size for cb in blocks)
        self.n_zero_crossings = sum(cb.zc_size for cb in blocks)
        self.x0 = _concat([cb.x0 for cb in blocks if cb.x_size])
        self.d0 = _concat([cb.d0 for cb in blocks if cb.d_size])
        self.zero_crossings_enabled = zero_crossings
        self.n_modes = sum(cb.m_size for cb in blocks)
        self.m0 = _concat([cb.m0 for cb in blocks if cb.m_size])
        self.mode_blocks = [cb for cb in blocks if cb.m_size]
        self.time_event_blocks = [cb for cb in blocks if cb.block.time_events]
        self.rates = sorted({cb.rate for cb in blocks if cb.rate.is_discrete},
                            key=lambda r: (r.period, r.offset))
        self._rate_index = {r: i for i, r in enumerate(self.rates)}
        self.loop_solvers: dict = {}
        self.signal_index = {s.name: s.id for s in signals}
        for alias, target in aliases.items():
            self.signal_index[alias] = self.signal_index[target]
        self.update_blocks = [cb for cb in blocks if cb.block.has_update()]
        self.zc_blocks = [cb for cb in blocks if cb.zc_size]
        self.start_blocks = [cb for cb in blocks if cb.block.has_initial_conditions()]
        self.zc_directions = _concat([cb.zc_directions for cb in self.zc_blocks]).astype(int)
        # which signals are located by bisection (the others fire at major steps only)
        self.zc_located = np.concatenate(
            [np.full(cb.zc_size, cb.zc_located) for cb in self.zc_blocks]
            or [np.zeros(0, dtype=bool)])
        self.zc_all_located = bool(np.all(self.zc_located))
        self.log_requests = [(cb, name or cb.path, port, dec) for cb in blocks
                             for (port, name, dec) in cb.block.logs]
        self.code = GeneratedCode(self)
        held = [s.id for cb in blocks if not cb.rate.is_continuous for s in
                (signals[i] for i in cb.outputs)]
        self.held_signals = held
        # held outputs the derivatives read: a change at a hit means a solver reset
        self.held_feeding_continuous = sorted(set(held) & self._minor_dependencies())

    # ---- lookups ------------------------------------------------------------------------
    def rate_index(self, rate: SampleTime) -> int:
        return self._rate_index[rate]

    def signal(self, name: str) -> Signal:
        """The Signal named 'path.port' (or a subsystem port alias)."""
        if name not in self.signal_index:
            raise DiagramError(f"no signal '{name}' in model '{self.name}'."
                               + did_you_mean(name, self.signal_index))
        return self.signals[self.signal_index[name]]

    def block(self, path: str) -> CompiledBlock:
        for cb in self.blocks:
            if cb.path == path:
                return cb
        raise DiagramError(f"no block '{path}' in model '{self.name}'."
                           + did_you_mean(path, [cb.path for cb in self.blocks]))

    def state_names(self) -> list[str]:
        """One name per continuous state element: 'path' or 'path[i]'."""
        names = []
        for cb in self.blocks:
            if cb.x_size == 1:
                names.append(cb.path)
            else:
                names += [f"{cb.path}[{i}]" for i in range(cb.x_size)]
        return names

    # ---- run contexts -----------------------------------------------------------------
    def new_context(self, state: SimState | None = None) -> Context:
        """A fresh run Context: the initial discrete states and modes, no held outputs;
        or, from a SimState, a copy of its discrete states, modes and held outputs."""
        from .context import Context
        if state is not None:
            return Context.from_state(self, state)
        return Context(self, self.d0, self.m0, self.initial_held())

    def initial_held(self) -> list:
        """The held outputs a run starts from: None (not computed yet), except the outputs
        of blocks inside conditional subsystems (their initial outputs)."""
        return self.contexts.initial_held(len(self.signals))

    def block_inputs(self, cb: CompiledBlock, S: Sequence[Any]) -> tuple:
        return tuple(S[sid] for sid in cb.inputs)

    def hits_at(self, t: float, init: bool = False) -> list[bool]:
        return [init or r.is_hit(t) for r in self.rates] + [init]

    # ---- error reporting (used by the checked variants) ------------------------------
    def blame(self, exc: BaseException, where: str, t: float, x: np.ndarray | None,
              names: Sequence[str] = (), inputs: Sequence[Any] = ()) -> SimulationError:
        """A SimulationError for exception `exc` raised at `where` (a block's callback),
        naming the time and the inputs it was given."""
        block = where.split("'")[1] if "'" in where else None
        if isinstance(exc, SimulationError) and exc.block:
            return exc
        cause = str(exc) if isinstance(exc, BlocksimError) else f"{type(exc).__name__}: {exc}"
        err = SimulationError(f"{where} failed at t = {float(t):.9g} s"
                              f"{_describe_inputs(names, inputs)}: {cause}",
                              time=float(t), block=block,
                              state=None if x is None else np.array(x, dtype=float))
        err.__cause__ = exc
        return err

    def check_value(self, value: Any, key: int, t: float, x: np.ndarray | None,
                    names: Sequence[str] = (), inputs: Sequence[Any] = ()) -> None:
        """Refuse `value` (signal `key`'s, or for key −1 − i block i's derivatives) if its
        shape is not the compiled one or it is not finite."""
        if key >= 0:
            sig = self.signals[key]
            cb = self.blocks[sig.block]
            where = f" at {cb.origin}" if cb.origin else ""
            what, shape = f"output '{sig.name}' ({cb.type_name}{where})", sig.shape
        else:
            cb = self.blocks[-1 - key]
            what, shape = f"derivative of block {cb.label}", cb.x_shape
        got = np.shape(value)
        if got != shape and not (key < 0 and int(np.prod(got, dtype=int)) == cb.x_size
                                 and len(shape) > 1):
            raise SimulationError(f"{what} has shape {got}, expected {shape}",
                                  time=float(t), block=cb.path)
        try:
            finite = np.all(np.isfinite(np.asarray(value, dtype=float)))
        except (TypeError, ValueError):
            raise SimulationError(f"{what} is not numeric: {value!r}",
                                  time=float(t), block=cb.path) from None
        if not finite:
            raise SimulationError(f"{what} is not finite at t = {float(t):.9g} s"
                                  f"{_describe_inputs(names, inputs)}: {_short(value)}",
                                  time=float(t), block=cb.path,
                                  state=np.array(x, dtype=float))

    # ---- structure ------------------------------------------------------------------
    def _minor_dependencies(self) -> set[int]:
        from .codegen import _minor_cone
        return _minor_cone(self)[1]

    def jacobian_sparsity(self) -> sp.csr_matrix:
        """Structural nonzeros of d(dx/dt)/dx, from the wiring (scipy sparse, bool)."""
        dep = {}
        for item in self.order:
            tasks = item.tasks if hasattr(item, "torn") else [item]
            group = set()
            for task in tasks:
                if task.block.x_size:
                    group.add(task.block.index)
                for i in task.feedthrough:
                    group |= dep.get(task.block.inputs[i], set())
            for task in tasks:
                if not task.rate.is_continuous:
                    continue
                for sid in task.signals:
                    dep[sid] = group if hasattr(item, "torn") else group.copy()
        rows, cols = [], []
        for cb in self.blocks:
            if not cb.x_size:
                continue
            sources = {cb.index}
            for sid in cb.inputs:
                sources |= dep.get(sid, set())
            for j in sources:
                src = self.blocks[j]
                r = np.arange(cb.x_start, cb.x_start + cb.x_size)
                c = np.arange(src.x_start, src.x_start + src.x_size)
                rr, cc = np.meshgrid(r, c, indexing="ij")
                rows.append(rr.ravel())
                cols.append(cc.ravel())
        n = self.n_states
        if not rows:
            return sp.csr_matrix((n, n), dtype=bool)
        data = np.ones(sum(len(r) for r in rows), dtype=bool)
        return sp.csr_matrix((data, (np.concatenate(rows), np.concatenate(cols))), shape=(n, n))

    def describe(self) -> str:
        """The schedule, state layout and sample times, as `blocksim check` prints them."""
        lines = [f"model '{self.name}': {len(self.blocks)} blocks, {len(self.signals)} signals, "
                 f"{self.n_states} continuous states, {self.n_discrete} discrete states, "
                 f"{self.n_zero_crossings} zero crossings, {self.n_modes} modes"]
        lines.append("sample times: " + ", ".join(
            ["continuous"] + [str(r) for r in self.rates]))
        lines.append("sorted order (output tasks):")
        for k, item in enumerate(self.order, 1):
            if hasattr(item, "torn"):
                lines.append(f"  {k:3d}. algebraic loop [{', '.join(item.blocks)}] "
                             f"(torn at {', '.join(t.block.path for t in item.torn)})")
            else:
                ports = ", ".join(item.block.block.output_ports[p].name for p in item.ports)
                lines.append(f"  {k:3d}. {item.block.path}.{{{ports}}} ({item.block.type_name}, "
                             f"{item.rate})")
        for title, v, start, size, note in (
                ("continuous states:", "x", "x_start", "x_size", lambda cb: f"shape {cb.x_shape}"),
                ("discrete/work states:", "d", "d_start", "d_size", lambda cb: f"({cb.rate})"),
                ("modes:", "m", "m_start", "m_size",
                 lambda cb: "(decided at every evaluation)" if cb.modes_at_instant else "held")):
            held = [cb for cb in self.blocks if getattr(cb, size)]
            if held:
                lines.append(title)
            for cb in held:
                a = getattr(cb, start)
                lines.append(f"  {v}[{a}:{a + getattr(cb, size)}] {cb.path} {note(cb)}")
        lines += self.contexts.describe()
        return "\n".join(lines)


def _describe_inputs(names, inputs) -> str:
    """' with input in1 = 0.5, in2 = [1 2]' for the inputs a callback was given."""
    parts = [f"{name} = {_short(value)}" for name, value in zip(names, inputs)
             if not isinstance(value, Unavailable)]
    if not parts:
        return ""
    return f" with input{'s' if len(parts) > 1 else ''} " + ", ".join(parts)


def _short(value) -> str:
    """A value in a message: a number as %g, a small array in full, a large one cut."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return repr(value)
    if array.ndim == 0:
        return f"{float(array):.9g}"
    return np.array2string(array, precision=6, threshold=8, max_line_width=80)


def _concat(parts) -> np.ndarray:
    parts = [np.ravel(p) for p in parts if p is not None]
    return np.concatenate(parts).astype(float) if parts else np.zeros(0)
