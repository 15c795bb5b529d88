"""Model: a compiled diagram — sorted tasks, state layout and its generated hot path.

A Model holds the run's discrete/work state `discrete` (D), its modes `modes` (M) and
the held outputs of discrete and constant tasks `held_values` (H) between major steps;
a continuous state vector is passed in by the solver. One run at a time per Model: compile another one
(cheap) for parallel runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .codegen import Unavailable, generate_crossings, generate_major, generate_minor
from .errors import (BlocksimError, DiagramError, SimulationError, StopSimulation,
                     did_you_mean)


@dataclass
class SimState:
    """Everything needed to continue a run: time (s), continuous state, discrete/work
    state, the held outputs of discrete and constant blocks and the modes."""
    t: float
    x: np.ndarray
    d: np.ndarray
    held: list = field(default_factory=list)
    modes: np.ndarray | None = None

    def copy(self) -> "SimState":
        return SimState(self.t, self.x.copy(), self.d.copy(),
                        [None if v is None else np.array(v, dtype=float) for v in self.held],
                        None if self.modes is None else self.modes.copy())


class Model:
    """The frozen, flat form of a diagram that `simulate` steps."""

    def __init__(self, diagram, blocks, signals, tasks, order, aliases, zero_crossings=True):
        self.diagram = diagram
        self.name = diagram.name
        self.blocks, self.signals, self.tasks, self.order = blocks, signals, tasks, order
        self.aliases = aliases
        self.n_states = sum(cb.x_size for cb in blocks)
        self.n_discrete = sum(cb.d_size for cb in blocks)
        self.n_zero_crossings = sum(cb.zc_size for cb in blocks)
        self.x0 = _concat([cb.x0 for cb in blocks if cb.x_size])
        self.d0 = _concat([cb.d0 for cb in blocks if cb.d_size])
        self.discrete = self.d0.copy()
        self.zero_crossings_enabled = zero_crossings
        self.n_modes = sum(cb.m_size for cb in blocks)
        self.m0 = _concat([cb.m0 for cb in blocks if cb.m_size])
        self.modes = self.m0.copy()
        # (offset, old modes) per block whose modes a deciding pass changed
        self.mode_changed: list = []
        self.mode_blocks = [cb for cb in blocks if cb.m_size]
        self.time_event_blocks = [cb for cb in blocks if cb.block.time_events]
        self.held_values: list = [None] * len(signals)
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
        self.minor = generate_minor(self)
        self.major = generate_major(self)              # modes held
        self.major_modes = generate_major(self, modes=True)   # modes decided first
        # (signals, dx/dt) in one pass, for fixed-step runs (first stage of the next step)
        self.major_dx = (generate_major(self, derivatives=True, modes=True)
                         if self.n_states else None)
        self.crossings = generate_crossings(self) if self.n_zero_crossings else None
        self._checked = None
        held = [s.id for cb in blocks if not cb.rate.is_continuous for s in
                (signals[i] for i in cb.outputs)]
        self.held_signals = held
        # held outputs the derivatives read: a change at a hit means a solver reset
        self.held_feeding_continuous = sorted(set(held) & self._minor_dependencies())

    # ---- lookups ------------------------------------------------------------------------
    def rate_index(self, rate) -> int:
        return self._rate_index[rate]

    def signal(self, name: str):
        """The Signal named 'path.port' (or a subsystem port alias)."""
        if name not in self.signal_index:
            raise DiagramError(f"no signal '{name}' in model '{self.name}'."
                               + did_you_mean(name, self.signal_index))
        return self.signals[self.signal_index[name]]

    def block(self, path: str):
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

    # ---- generic (major-step) evaluation ---------------------------------------
    def block_states(self, cb, x):
        """(x, d) of a block, and its modes after them if it declares any."""
        xb = db = None
        if cb.x_shape is not None:
            xb = _view(x, cb.x_start, cb.x_shape)
        if cb.d_shape is not None:
            db = _view(self.discrete, cb.d_start, cb.d_shape)
            db = db if cb.d_shape == () else db.copy()
        if cb.m_shape is not None:
            mb = _view(self.modes, cb.m_start, cb.m_shape)
            return xb, db, (mb if cb.m_shape == () else mb.copy())
        return xb, db

    def block_inputs(self, cb, S) -> tuple:
        return tuple(S[sid] for sid in cb.inputs)

    def hits_at(self, t: float, init: bool = False) -> list:
        return [init or r.is_hit(t) for r in self.rates] + [init]

    def checked(self):
        """(minor, major) generated with per-call checks, for init and diagnosis."""
        if self._checked is None:
            self._checked = (generate_minor(self, checked=True), generate_major(self, checked=True),
                             generate_major(self, checked=True, modes=True))
        return self._checked[:2]

    def checked_major_modes(self):
        """The checked major pass that decides modes first (initialisation)."""
        self.checked()
        return self._checked[2]

    def restore_modes(self):
        """Undo the mode changes noted in `mode_changed` since it was last cleared."""
        for start, old in reversed(self.mode_changed):
            self.modes[start:start + np.size(old)] = np.ravel(old)
        self.mode_changed.clear()

    def run_updates(self, t, x, S, hits) -> bool:
        """Discrete and work-state updates at a major step (after all outputs); True if a
        discrete or work state changed."""
        changed = False
        for cb in self.update_blocks:
            if cb.rate.is_discrete and not hits[self._rate_index[cb.rate]]:
                continue
            states = self.block_states(cb, x)
            u = self.block_inputs(cb, S)
            try:
                new = cb.block.update(t, u, *states)
            except (StopSimulation, SimulationError):
                raise
            except Exception as exc:
                raise self.blame(exc, f"block {cb.label} update", t, x,
                                 cb.block.input_names(), u) from exc
            if new is not None and cb.d_size:
                changed = self._store_discrete(cb, new, t) or changed
        return changed

    def zero_crossings(self, t, x, S) -> np.ndarray:
        g = np.empty(self.n_zero_crossings)
        for cb in self.zc_blocks:
            states = self.block_states(cb, x)
            u = self.block_inputs(cb, S)
            try:
                value = cb.block.zero_crossings(t, u, *states)
            except (StopSimulation, SimulationError):
                raise
            except Exception as exc:
                raise self.blame(exc, f"block {cb.label} zero_crossings", t, x,
                                 cb.block.input_names(), u) from exc
            g[cb.zc_start:cb.zc_start + cb.zc_size] = np.ravel(value)
        return g

    def run_events(self, t, x, S, fired) -> np.ndarray:
        """Call each block's event action for its fired signals; returns the new x."""
        x = np.array(x, dtype=float)
        for cb in self.zc_blocks:
            mine = fired[cb.zc_start:cb.zc_start + cb.zc_size]
            if not mine.any():
                continue
            states = self.block_states(cb, x)
            u = self.block_inputs(cb, S)
            try:
                new_x, new_d = cb.block.event(t, u, *states, mine.copy())
            except (StopSimulation, SimulationError):
                raise
            except Exception as exc:
                raise self.blame(exc, f"block {cb.label} event", t, x,
                                 cb.block.input_names(), u) from exc
            if new_x is not None and cb.x_size:
                x[cb.x_start:cb.x_start + cb.x_size] = np.ravel(new_x)
            if new_d is not None and cb.d_size:
                self._store_discrete(cb, new_d, t)
        return x

    def run_initial_conditions(self, t, x, S) -> np.ndarray:
        """Each block's initial_conditions at the start of a run; returns the new x."""
        x = np.array(x, dtype=float)
        for cb in self.start_blocks:
            xb, db = self.block_states(cb, x)[:2]
            try:
                new_x, new_d = cb.block.initial_conditions(t, self.block_inputs(cb, S), xb, db)
            except BlocksimError:
                raise
            except Exception as exc:
                raise self.blame(exc, f"block {cb.label} initial_conditions", t, x) from exc
            if new_x is not None and cb.x_size:
                x[cb.x_start:cb.x_start + cb.x_size] = np.ravel(new_x)
            if new_d is not None and cb.d_size:
                self._store_discrete(cb, new_d, t)
        return x

    def _store_discrete(self, cb, value, t) -> bool:
        """Write a block's new discrete state; True if it differs from the old one."""
        flat = np.ravel(np.asarray(value, dtype=float))
        if flat.size != cb.d_size:
            raise SimulationError(f"block {cb.label} returned a discrete state of {flat.size} "
                                  f"values at t = {t:.9g} s; it declares {cb.d_size}",
                                  time=float(t), block=cb.path)
        view = self.discrete[cb.d_start:cb.d_start + cb.d_size]
        if np.array_equal(view, flat):
            return False
        view[:] = flat
        return True

    # ---- error reporting (used by the checked variants) ------------------------------
    def blame(self, exc, where: str, t, x, names=(), inputs=()) -> SimulationError:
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

    def check_value(self, value, key, t, x, names=(), inputs=()):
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
    def _minor_dependencies(self) -> set:
        from .codegen import _minor_cone
        return _minor_cone(self)[1]

    def jacobian_sparsity(self):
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


def _view(array, start, shape):
    if shape == ():
        return float(array[start])
    size = int(np.prod(shape, dtype=int))
    return array[start:start + size].reshape(shape)


def _concat(parts) -> np.ndarray:
    parts = [np.ravel(p) for p in parts if p is not None]
    return np.concatenate(parts).astype(float) if parts else np.zeros(0)
