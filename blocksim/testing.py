"""A one-block test harness: a block's callbacks called as the engine calls them.

Like bdsim's `test_output` or PathSim's `Embedding`, without wiring a diagram:

    h = BlockHarness(blocks.Saturation(upper=1.0, lower=-1.0), {"in": 0.3})
    h.outputs()                              # {'out': 0.3}
    h.modes(u={"in": 2.0})                   # 1.0: the upper limit
    h.outputs(u={"in": 2.0}, m=0.0)          # {'out': 2.0}: the held mode's equation

The block is compiled alone, each input driven by a source of the given value's shape,
so its shapes, states, output tasks and their feedthrough, modes and cache entries are
what `compile()` makes of them in any diagram. Each method then calls the block as the
generated code does: an output task gets an `Unavailable` for every input it does not
feed through from (using it raises the engine's DiagramError), a block with modes gets
them as the fifth argument, the cache entries a callback uses are computed and passed
after the usual arguments, and a callback declared as a `Kernel` (contract point 11)
runs through the block's method as in a run. Values arrive as the engine hands them: a
float for shape (), otherwise a numpy array of the shape. Outputs and derivatives are
checked as the engine's checked pass checks them (shape, finiteness); a block's own
exception propagates unchanged.

Nothing is kept between calls: each takes `t` (s), `u`, `x`, `d` and `m`, by default
0 s, the inputs given at construction and the block's initial states and modes. `u` is a
mapping of input names (the others keep their construction values) or a sequence of
every input in port order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, NoReturn

import numpy as np

from .block import Block, Unavailable, Value
from .diagram.builders import Diagram
from .errors import DiagramError, ShapeError, SimulationError, did_you_mean

Inputs = Mapping[str, Any] | Sequence[Any] | None


class NotGiven:
    """The value of an input the harness was not given: any use of it raises a
    DiagramError asking for a value (only inputs of a declared tuple shape may be left
    out, their shape is known)."""

    def __init__(self, where: str) -> None:
        self.where = where

    def _refuse(self, *args: Any, **kwargs: Any) -> NoReturn:
        raise DiagramError(f"{self.where} is read but was not given to the harness: "
                           f"give it a value")

    def __repr__(self) -> str:
        return f"<not given {self.where}>"


for _name, _attr in list(vars(Unavailable).items()):
    if _attr is Unavailable._refuse:
        setattr(NotGiven, _name, NotGiven._refuse)


class _Source(Block):
    """An input's source in the harness's diagram: only its shape counts (never run)."""


class BlockHarness:
    """`block` compiled alone, its callbacks called as the engine calls them.

    inputs: each input's value, by name (a mapping) or in port order (a sequence); it
    fixes the input's shape and is the default `u` of every call. An input left out
    must declare a tuple shape; it is then `NotGiven`, refusing any use.
    name: the block's name in messages ('Gain.in'); default its type's name.
    zero_crossings: False as in `Diagram.add(..., zero_crossings=False)`: the modes are
    then decided before every `outputs` and `derivatives` call, as the engine does in
    every evaluation then.
    """

    def __init__(self, block: Block, inputs: Inputs = None, *, name: str | None = None,
                 zero_crossings: bool = True) -> None:
        if not isinstance(block, Block):
            raise DiagramError(f"BlockHarness: expected a Block, got {type(block).__name__}")
        self.block = block
        self.name = type(block).__name__ if name is None else name
        ports = block.input_ports
        given = self._by_name(inputs, "inputs")
        diagram = Diagram(f"harness_{self.name}")
        diagram.add(self.name, block, zero_crossings=zero_crossings)
        defaults = []
        for i, port in enumerate(ports):
            if port.name in given:
                value = given[port.name]
                shape = np.shape(value)
            elif isinstance(port.shape, tuple):
                value, shape = NotGiven(f"input '{self.name}.{port.name}'"), port.shape
            else:
                raise DiagramError(f"BlockHarness: input '{self.name}.{port.name}' has no "
                                   f"fixed shape: give it a value")
            source = _Source()
            source.add_output("out", shape=tuple(shape), feedthrough=False)
            diagram.add(f"_input{i}", source)
            diagram.connect(f"_input{i}.out", f"{self.name}.{port.name}")
            defaults.append(value)
        self.model = diagram.compile()
        self._cb = cb = self.model.block(self.name)
        self.input_shapes: dict[str, tuple] = {
            p.name: tuple(self.model.signals[sid].shape) for p, sid in zip(ports, cb.inputs)}
        self.output_shapes: dict[str, tuple] = {
            p.name: tuple(self.model.signals[sid].shape)
            for p, sid in zip(block.output_ports, cb.outputs)}
        self._u = tuple(v if isinstance(v, NotGiven) else
                        _signal(v, self.input_shapes[p.name], f"input '{self.name}.{p.name}'")
                        for p, v in zip(ports, defaults))
        self._tasks = [task for task in self.model.tasks if task.block is cb]
        states = self.model.new_context().block_states(cb, self.model.x0.copy())
        self.x0: Value | None = _copy(states[0])
        self.d0: Value | None = _copy(states[1])
        self.m0: Value | None = _copy(states[2]) if cb.m_shape is not None else None
        self.n_zero_crossings: int = cb.zc_size

    # ---- what compile() made of the block ----------------------------------------------
    @property
    def feedthrough(self) -> dict[str, tuple[str, ...]]:
        """Each output's direct-feedthrough inputs, by name, as the engine reads them: the
        outputs one `outputs` call computes share the union of theirs."""
        names = self.block.input_names()
        found = {}
        for task in self._tasks:
            for p in task.ports:
                found[self.block.output_ports[p].name] = tuple(
                    names[i] for i in sorted(task.feedthrough))
        return {name: found[name] for name in self.block.output_names()}

    # ---- the callbacks ----------------------------------------------------------------
    def outputs(self, t: float = 0.0, u: Inputs = None, x: Any = None, d: Any = None,
                m: Any = None, *, decide_modes: bool = False) -> dict[str, Value]:
        """Every output by port name, from one evaluation: each output task called with
        the inputs it feeds through from, each cache entry computed once, before its
        first user. decide_modes: decide the modes first from `m`, as a major step's
        pass does (before the first task that reads an input; a block whose outputs
        read none decides them after its outputs)."""
        t, u, x, d, m = self._point(t, u, x, d, m)
        caches: dict[int, Any] = {}
        values: dict[int, Value] = {}
        decided = not (decide_modes or self._cb.modes_at_instant) or self._cb.m_shape is None
        for task in self._tasks:
            ut = self._task_inputs(task.feedthrough, u)
            if not decided and (task.feedthrough or not u):
                m, decided = self.block.modes(t, ut, x, d, m), True
            extra = self._caches(self.block.cache_user(task.ports), caches, t, ut, x, d, m)
            result = task.calc(t, ut, x, d, *self._modes(m), *extra)
            if len(task.ports) == 1:
                values[task.ports[0]] = result
            else:
                parts = tuple(result)
                if len(parts) != len(task.ports):
                    names = ", ".join(self.block.output_ports[p].name for p in task.ports)
                    raise SimulationError(f"block '{self.name}' outputs {names}: the callback "
                                          f"returned {len(parts)} values", block=self.name)
                values.update(zip(task.ports, parts))
        out = {}
        for p, port in enumerate(self.block.output_ports):
            self.model.check_value(values[p], self._cb.outputs[p], t, _flat(x))
            out[port.name] = values[p]
        return out

    def output(self, name: str, t: float = 0.0, u: Inputs = None, x: Any = None,
               d: Any = None, m: Any = None, *, decide_modes: bool = False) -> Value:
        """The output `name` (see `outputs`)."""
        names = self.block.output_names()
        if name not in names:
            raise DiagramError(f"{self.name} has no output '{name}'." + did_you_mean(name, names))
        return self.outputs(t, u, x, d, m, decide_modes=decide_modes)[name]

    def derivatives(self, t: float = 0.0, u: Inputs = None, x: Any = None, d: Any = None,
                    m: Any = None) -> Value:
        """dx/dt, from every input and the cache entries the derivatives use."""
        if self._cb.x_shape is None:
            raise DiagramError(f"{self.name} declares no continuous state")
        t, u, x, d, m = self._point(t, u, x, d, m)
        if self._cb.modes_at_instant:
            m = self.block.modes(t, self._task_inputs(self._deciding_feedthrough(), u), x, d, m)
        extra = self._caches("derivatives", {}, t, u, x, d, m)
        value = self.block.derivatives(t, u, x, d, *self._modes(m), *extra)
        self.model.check_value(value, -1 - self._cb.index, t, _flat(x))
        return value

    def update(self, t: float = 0.0, u: Inputs = None, x: Any = None, d: Any = None,
               m: Any = None) -> Value | None:
        """The new discrete state `update` returns (None: unchanged), from every input."""
        t, u, x, d, m = self._point(t, u, x, d, m)
        new = self.block.update(t, u, x, d, *self._modes(m))
        if new is not None and self._cb.d_shape is not None:
            _check_size(new, self._cb.d_size, f"block '{self.name}' update", "discrete state")
        return new

    def zero_crossings(self, t: float = 0.0, u: Inputs = None, x: Any = None,
                       d: Any = None, m: Any = None) -> np.ndarray:
        """The zero-crossing signals as one float array, from every input."""
        if not self.n_zero_crossings:
            raise DiagramError(f"{self.name} declares no zero crossings")
        t, u, x, d, m = self._point(t, u, x, d, m)
        g = np.ravel(np.asarray(self.block.zero_crossings(t, u, x, d, *self._modes(m)),
                                dtype=float))
        _check_size(g, self.n_zero_crossings, f"block '{self.name}' zero_crossings",
                    "zero-crossing signals")
        return g

    def modes(self, t: float = 0.0, u: Inputs = None, x: Any = None, d: Any = None,
              m: Any = None) -> Value:
        """The modes decided at the instant from the held ones `m`, with the inputs the
        engine gives `modes`: those of its first output that reads an input (all inputs
        if none does)."""
        if self._cb.m_shape is None:
            raise DiagramError(f"{self.name} declares no modes")
        t, u, x, d, m = self._point(t, u, x, d, m)
        return self.block.modes(t, self._task_inputs(self._deciding_feedthrough(), u), x, d, m)

    def event(self, fired: Sequence[bool], t: float = 0.0, u: Inputs = None, x: Any = None,
              d: Any = None, m: Any = None) -> tuple[Value | None, Value | None]:
        """(new x, new d) the block's event action returns for the crossings `fired`
        (one bool per zero-crossing signal), from every input."""
        fired = np.array(fired, dtype=bool)
        if fired.shape != (self.n_zero_crossings,):
            raise ShapeError(f"{self.name}: fired has shape {fired.shape}, expected "
                             f"({self.n_zero_crossings},): one per zero-crossing signal")
        t, u, x, d, m = self._point(t, u, x, d, m)
        return self.block.event(t, u, x, d, *self._modes(m), fired)

    def initial_conditions(self, t: float = 0.0, u: Inputs = None, x: Any = None,
                           d: Any = None) -> tuple[Value | None, Value | None]:
        """(x, d) `initial_conditions` returns at the start of a run, from every input."""
        t, u, x, d, _ = self._point(t, u, x, d, None)
        return self.block.initial_conditions(t, u, x, d)

    def cache(self, name: str, t: float = 0.0, u: Inputs = None, x: Any = None,
              d: Any = None, m: Any = None) -> Any:
        """The value of cache entry `name`, computed from the inputs every one of its
        users feeds through from (the only ones it may read)."""
        entries = {c.name: c for c in self.block.caches}
        if name not in entries:
            raise DiagramError(f"{self.name} has no cache entry '{name}'."
                               + did_you_mean(name, entries))
        entry = entries[name]
        t, u, x, d, m = self._point(t, u, x, d, m)
        readable = set(range(len(u)))
        for task in self._tasks:
            if self.block.cache_user(task.ports) in entry.used_by:
                readable &= task.feedthrough
        return entry.compute(t, self._task_inputs(readable, u), x, d, *self._modes(m))

    # ---- helpers ------------------------------------------------------------------------
    def _point(self, t, u, x, d, m):
        """The call's arguments in the engine's form, defaults filled in."""
        cb = self._cb
        if m is not None and cb.m_shape is None:
            raise DiagramError(f"{self.name} declares no modes: m must be None")
        return (float(t), self._call_inputs(u),
                _copy(self.x0) if x is None else _state(x, cb.x_shape, self.name, "x"),
                _copy(self.d0) if d is None else _state(d, cb.d_shape, self.name, "d"),
                _copy(self.m0) if m is None else _state(m, cb.m_shape, self.name, "m"))

    def _call_inputs(self, u) -> tuple:
        given = self._by_name(u, "u")
        values = []
        for port, default in zip(self.block.input_ports, self._u):
            if port.name in given:
                default = _signal(given[port.name], self.input_shapes[port.name],
                                  f"input '{self.name}.{port.name}'")
            values.append(_copy(default))
        return tuple(values)

    def _by_name(self, values, what) -> dict:
        """A mapping of input names, or a sequence of every input in port order, as a dict."""
        names = self.block.input_names()
        if values is None:
            return {}
        if isinstance(values, Mapping):
            for key in values:
                if key not in names:
                    raise DiagramError(f"{self.name} has no input '{key}'."
                                       + did_you_mean(str(key), names))
            return dict(values)
        if isinstance(values, str) or not isinstance(values, Sequence):
            raise DiagramError(f"{self.name}: {what} must be a mapping of input names or a "
                               f"sequence of {len(names)} values in port order, got {values!r}")
        if len(values) != len(names):
            raise DiagramError(f"{self.name}: {what} gives {len(values)} values, the block has "
                               f"{len(names)} inputs ({', '.join(names)})")
        return dict(zip(names, values))

    def _task_inputs(self, feedthrough, u) -> tuple:
        return tuple(value if i in feedthrough else
                     Unavailable(f"input '{self.name}.{port.name}'")
                     for i, (port, value) in enumerate(zip(self.block.input_ports, u)))

    def _deciding_feedthrough(self):
        for task in self._tasks:
            if task.feedthrough or not self._cb.inputs:
                return task.feedthrough
        return set(range(len(self._cb.inputs)))

    def _modes(self, m) -> tuple:
        return () if self._cb.m_shape is None else (m,)

    def _caches(self, user, computed, t, u, x, d, m) -> tuple:
        values = []
        for j, entry in enumerate(self.block.caches):
            if user in entry.used_by:
                if j not in computed:
                    computed[j] = entry.compute(t, u, x, d, *self._modes(m))
                values.append(computed[j])
        return tuple(values)


def _signal(value, shape, where) -> Value:
    """A signal as the engine hands it to a callback: float for (), else an array."""
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise DiagramError(f"{where}: expected a number or an array of numbers, got "
                           f"{value!r}") from None
    if array.shape != tuple(shape):
        raise ShapeError(f"{where} has shape {array.shape}, expected {tuple(shape)}")
    return float(array) if array.shape == () else array


def _state(value, shape, block, what) -> Value:
    if shape is None:
        raise DiagramError(f"{block} declares no {_STATE_NAMES[what]}: {what} must be None")
    return _signal(value, shape, f"{block}: {what}")


_STATE_NAMES = {"x": "continuous state", "d": "discrete state", "m": "modes"}


def _check_size(value, size, where, what):
    got = int(np.size(value))
    if got != size:
        raise SimulationError(f"{where} returned {got} {what}, the block declares {size}")


def _copy(value):
    return value.copy() if isinstance(value, np.ndarray) else value


def _flat(x):
    return np.zeros(0) if x is None else np.ravel(np.asarray(x, dtype=float))

