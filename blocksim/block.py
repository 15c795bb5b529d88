"""The block protocol: what a block declares and which pure callbacks it implements.

Contract for whoever writes a block (the engine relies on each point):

1. Parameters are class attributes of type `Param`; the constructor binds positional
   and keyword arguments to them in declaration order, checks each, stores it as an
   attribute, then calls `check()` (cross-parameter validation, raise
   `ParameterError` via `self.fail`) and `setup()` (declarations). Never override
   `__init__`. `parameter_specs()` lists the declarations (name → Param), `params()`
   an instance's values.
2. `setup()` declares ports, states, sample time and zero crossings with the `add_*`
   and `set_sample_time` methods. Output shapes may be fixed tuples, the name of an
   input whose shape they copy, or a callable of the mapping of input shapes (reading
   an input not known yet defers it; `get(name, default)` offers a default for loops,
   see shapes.py). An input's shape is None (any), a tuple, or a callable that raises
   ShapeError for a shape it refuses.
3. Callbacks are pure functions of their arguments and the parameters. They receive
   `t` (s), `u` (a tuple of the input values in port order), `x` (the continuous
   state, `None` if there is none) and `d` (the discrete/work state, `None` if none).
   A state or signal of shape () arrives as a float, any other as a numpy array of its
   shape. Never mutate `u`, `x` or `d`; return new values.
   - `outputs(t, u, x, d)` computes every output declared without its own `calc`, as
     one value, or a tuple in declaration order when there are several. An output with
     `calc=f` is computed by `f(t, u, x, d)` alone. Inputs a port does not feed through
     to are not available to it (they hold a placeholder that refuses to be used).
   - `derivatives(t, u, x, d)` returns dx/dt of the continuous state's shape.
   - `update(t, u, x, d)` runs at the block's sample hits (every major step for a
     continuous block) after all outputs; it returns the new discrete state or None.
     It may raise `StopSimulation` to end the run or `AssertionFailure` to fail it.
   - `zero_crossings(t, u, x, d)` returns the zero-crossing signals; when one crosses
     zero in its declared direction the engine locates the time and calls
     `event(t, u, x, d, fired)` (`fired`: bool array), which returns `(x, d)` with the
     new states (either may be None: unchanged). Every event resets the solver.
   - `initial_conditions(t, u, x, d)` runs once at the start of a run (not when it
     continues from a saved state), after the first outputs, and returns `(x, d)` as
     `event` does: a state whose initial value comes from an input (an Integrator's
     external x0). The engine then computes the outputs again.
4. Blocks hold no run-time state: anything that must be remembered between steps (a
   last input, a history buffer, a random generator's counter) is declared
   discrete/work state and changed only through `update` or `event`; a discrete
   choice that decides the block's equations is a mode (point 7).
5. Optional hooks for linearisation (`blocksim.linearize`):
   - `jacobian(t, u, x, d)` returns the block's exact Jacobian at a point as
     `(A, B, C, D)`: A = d(state map)/d(state), B = d(state map)/d(inputs),
     C = d(outputs)/d(state), D = d(outputs)/d(inputs). The state is the continuous
     state (the map its derivatives) or, for a discrete block, the discrete state (the
     map its update); inputs and outputs are every port's values flattened (row-major)
     and concatenated in declaration order; a part may be None when the block has no
     state. Return None (the default) to let the engine differentiate the callbacks
     numerically; return it also where the block is not smooth at the point.
   - `solver_jacobian()` returns True when the implicit solvers (radau, bdf) should
     take the model's Jacobian d(dx/dt)/dx from the blocks' Jacobians, joined through
     the wiring as `linearize` joins them (this block's `jacobian`, the others
     differentiated one by one), instead of finite differences of the whole model:
     where `jacobian` is exact and a difference column is costly (an FMU's directional
     derivatives). Default False.
   - `linear_delay()` returns τ (s) if the block is a pure delay out(t) = in(t − τ);
     linearisation then refuses it, or replaces it by a Padé approximation on request.
     Default None.
   - `running_state(d)` returns the discrete/work state `d` as the block has it on its
     running branch, after its first hit: a block whose first hit differs (a start-up
     flag, Simulink's out[0] = x0) is linearised in discrete time there, not on its
     start-up branch. Default `d`.
6. Declare direct feedthrough per output honestly: an output that reads an input at
   the same instant must list it, an output that does not must not, or the engine
   reports false algebraic loops or computes with stale values.
7. Modes (`add_modes(initial, shape)`): discrete state that selects which equations a
   block obeys — a relay on or off, a limit reached, a segment of a source. They live
   in the run's arrays like discrete state, and a block declaring them receives them
   as a fifth argument `m` in every callback: `outputs(t, u, x, d, m)`,
   `derivatives(t, u, x, d, m)`, `update(t, u, x, d, m)`, `zero_crossings(t, u, x, d,
   m)`, `event(t, u, x, d, m, fired)`, and an output's `calc(t, u, x, d, m)`.
   `modes(t, u, x, d, m)` returns the modes decided at the instant from the held ones
   `m`. The engine calls it only at major steps — before the block's outputs, at the
   start, at every major step and on the right side of every event — and holds the
   result through every stage of a solver step, so within a step the block's
   equations are smooth and its zero crossings locate each switch. `modes` may read
   the inputs its outputs feed through from (all inputs if no output feeds through,
   then it runs after every output of the pass). Zero-crossing signals may depend on
   the mode (a relay that is off watches u − on_point, one that is on watches
   off_point − u); after an event the engine reads them afresh with the new modes,
   and a jump the mode change itself causes is not a crossing.
   With zero crossings off for the block (`Diagram.add(..., zero_crossings=False)`,
   `zero_crossings: off` in a file) or the whole diagram, `modes` runs at every
   evaluation instead (the mode is the instantaneous one, as without Simulink's
   zero-crossing detection) and its crossings fire events only at major steps,
   unlocated.
8. Time events (`add_time_events()`): a block whose switching instants are known in
   advance implements `next_time_event(t)`, the first such instant strictly after t
   (inf if none). The loop lands on it exactly, like a sample hit; there the left
   value is recorded with the held modes, then modes are updated, so a sample hit at
   the same instant sees the new value.
9. Cache entries (`add_cache(name, compute, used_by)`, Drake's cache entries): where an
   output and the derivatives need one expensive computation (a manipulator's forward
   dynamics gives both q̈ and the load force), declare it once. The engine computes
   `compute(t, u, x, d[, m])` at most once per evaluation, just before its first user,
   and passes its value to each user as one more argument after the usual ones
   (`derivatives(t, u, x, d, dynamics)`, an output's `calc(t, u, x, d, dynamics)`), in
   declaration order when several. The value is a local of that one evaluation, never
   stored on the block nor carried to the next one: point 4 holds.
10. Optional class-level hooks the tools read:
   - `example`: a dict of parameter values (or a callable returning one) that builds
     an instance for the block reference (`blocksim blocks`, docs/blocks.md) when the
     block has required parameters; every registered block needs one then, so the
     reference can list its ports.
   - `has_update()`: True when the class overrides `update` (the engine calls `update`
     at the block's sample hits, or every major step for a continuous block, only
     then); override it where `update` is defined but does nothing for some parameter
     values (an Integrator without a reset), so the loop skips the call.
   - Object types for a file's `objects:` section (a `SerialArm`) are not blocks: a
     library module lists them in `__objects__`; each is built by
     `from_config(data, evaluate)` (a classmethod: `data` the entry's mapping,
     `evaluate` the file's expression evaluator), or from its keyword arguments when it
     has none, and written back by `dump` through `to_config()`.
   - Testing a block alone: `blocksim.testing.BlockHarness(block, inputs)` compiles it
     by itself and calls its callbacks as the engine does (`Unavailable` inputs where an
     output does not feed through, modes, cache entries, kernels), for a test to read
     its outputs, derivatives, updates, zero crossings, modes and events.
11. Kernels, for the accelerated mode (`simulate(..., mode="accelerated")`): a block's
   numeric work is written once, as pure module-level functions that both modes call —
   plain Python in normal mode, compiled by numba in accelerated mode. `Kernel(function,
   *params)` binds one to the block's parameters (floats, ints, bools, numpy arrays, or
   tuples of them): calling it calls `function(*args, *params)`. Declare
   `self.add_kernel(name, function, *params)` in `setup()` for a callback ("outputs",
   "derivatives", "update", "zero_crossings", "modes"): the base class's method then
   calls it, so the block writes no method of that name. An output's `calc` and a cache
   entry's `compute` may be a `Kernel` too. A kernel's body keeps to what numba compiles
   in nopython mode: numpy arrays of float64, floats, ints, bools and tuples of them;
   no Python objects, dicts, exceptions with computed messages or `self` (it may call
   plain module-level helper functions: they are compiled with it, or a helper's
   `COMPILED_BODY` attribute names the body compiled in its place, as
   blocks/_jit.py's `jitable(compiled=g)` sets it); every branch
   type-stable (a scalar signal is a float in all of them); a choice between equations
   that a parameter makes is made in `setup()` by choosing the kernel. One kernel may
   serve scalar and array signals by branching on `isinstance(v, float)` or `a.ndim`:
   numba compiles it per type and drops the branch that does not apply. A callback
   without a kernel still works in accelerated mode, called back from the compiled code
   at a cost the run's warning names.
   Where the input shapes decide the kernels' types (a Mux of scalars or of vectors, a
   Demux into equal parts), `shape_kernels(input_shapes)` returns them once the compiler
   knows the shapes: {"outputs": Kernel} for the outputs, or {port name: Kernel} for
   ports each computed by its own kernel, as with `calc`.
   A declared kernel is the callback in both modes: the engine calls the kernel's
   function directly, also where the block's class defines a method of that name (a
   block may keep one for the parameter values its kernels do not cover) — unless that
   method is defined outside the kernel's top-level package (a user's subclass
   overriding a library block's callback: its method is called). In the compiled code, an input an
   output does not feed through from arrives as 0.0 (normal mode: an `Unavailable`),
   and `None` for a missing x or d is numba's none: test `x is None` only if needed.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType
from typing import Any, NoReturn

import numpy as np

from .errors import DiagramError, ParameterError, did_you_mean
from .limits import MAX_PORTS
from .params import Param
from .sample_time import CONTINUOUS, INHERITED, SampleTime, as_sample_time

DIRECTIONS = {"rising": 1, "falling": -1, "either": 0, 1: 1, -1: -1, 0: 0}

# A signal or state value as callbacks see it: a float for shape (), else an array.
Value = float | np.ndarray
# A shape declaration: a tuple, the name of an input to copy, a callable of the input
# shapes, or None (see `add_output`).
ShapeSpec = tuple | str | Callable[..., tuple] | None


class Unavailable:
    """What a callback receives for an input its output does not feed through from: any
    use of it raises a DiagramError asking for the feedthrough to be declared."""

    def __init__(self, where: str) -> None:
        self.where = where

    def _refuse(self, *args: Any, **kwargs: Any) -> NoReturn:
        raise DiagramError(f"{self.where} is read by an output declared without "
                           f"feedthrough from it: declare the feedthrough")

    __array__ = __float__ = __index__ = __len__ = __iter__ = __getitem__ = _refuse
    __add__ = __radd__ = __sub__ = __rsub__ = __mul__ = __rmul__ = _refuse
    __truediv__ = __rtruediv__ = __pow__ = __rpow__ = __neg__ = __matmul__ = _refuse
    __rmatmul__ = __lt__ = __le__ = __gt__ = __ge__ = __bool__ = __abs__ = _refuse

    def __repr__(self) -> str:
        return f"<unavailable {self.where}>"


class Kernel:
    """A pure function bound to parameter values: `Kernel(f, *params)(*args)` is
    `f(*args, *params)` (point 11 of the contract). The accelerated mode compiles `f`
    and passes `params` to it as arrays and numbers."""

    __slots__ = ("function", "params")

    def __init__(self, function: Callable, *params: Any) -> None:
        if not callable(function) or isinstance(function, Kernel):
            raise TypeError(f"Kernel: expected a plain function, got {function!r}")
        self.function, self.params = function, params

    def __call__(self, *args: Any) -> Any:
        return self.function(*args, *self.params)

    def __repr__(self) -> str:
        return f"Kernel({getattr(self.function, '__qualname__', self.function)})"


# The attribute of a kernel's helper naming the body the accelerated mode compiles in
# its place (set by blocks/_jit.py's `jitable(compiled=g)`; absent: the helper itself).
COMPILED_BODY = "__blocksim_compiled__"


def compiled_body(function):
    """The function the accelerated mode compiles for `function` (itself, or the body
    its COMPILED_BODY attribute names)."""
    return getattr(function, COMPILED_BODY, None) or function


KERNEL_CALLBACKS = ("outputs", "derivatives", "update", "zero_crossings", "modes")


def callback_kernel(callback) -> Kernel | None:
    """The Kernel that computes `callback` (a Kernel, or a block's bound callback method
    for which the block declared one, see point 11), or None: a plain Python callback."""
    if isinstance(callback, Kernel):
        return callback
    block = getattr(callback, "__self__", None)
    name = getattr(callback, "__name__", None)
    if not isinstance(block, Block) or name not in KERNEL_CALLBACKS:
        return None
    kernel = block.kernels.get(name)
    if kernel is None:
        return None
    method = getattr(type(block), name)
    if method is getattr(Block, name) or _package(method) == _package(kernel.function):
        return kernel
    return None


def _package(function) -> str:
    return (getattr(function, "__module__", None) or "").split(".")[0]


class InputPort:
    """An input: `shape` None accepts any shape; a tuple demands that shape."""

    def __init__(self, name: str, shape: ShapeSpec = None, doc: str = "", unit: str = "") -> None:
        self.name, self.shape, self.doc, self.unit = name, shape, doc, unit


class OutputPort:
    """An output: shape spec, the inputs it feeds through from, and its own calc (or None)."""

    def __init__(self, name: str, shape: ShapeSpec, feedthrough: bool | Sequence[str],
                 calc: Callable | None, doc: str = "", unit: str = "") -> None:
        self.name, self.shape, self.feedthrough = name, shape, feedthrough
        self.calc, self.doc, self.unit = calc, doc, unit


class StateDecl:
    """A continuous or discrete state group: initial value and shape spec."""

    def __init__(self, initial: Any, shape: ShapeSpec = None) -> None:
        self.initial = np.array(initial, dtype=float)
        self.shape = shape


class CacheDecl:
    """A per-evaluation cache entry: `compute(t, u, x, d[, m])`, handed to `used_by`."""

    def __init__(self, name: str, compute: Callable, used_by: Sequence[str]) -> None:
        self.name, self.compute, self.used_by = name, compute, tuple(used_by)


class ZeroCrossingDecl:
    """`count` zero-crossing signals (int, input name or callable) and their directions."""

    def __init__(self, count: int | str | Callable[..., int], directions: Any) -> None:
        self.count, self.directions = count, directions


class Block:
    """Base class of every block; see the module docstring for the contract."""

    _params: dict[str, Param] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        params = {}
        for base in reversed(cls.__mro__[1:]):
            params.update(getattr(base, "_params", {}))
        for name, value in vars(cls).items():
            if isinstance(value, Param):
                params[name] = value
        cls._params = params

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        cls = type(self)
        names = list(cls._params)
        if len(args) > len(names):
            raise ParameterError(f"{cls.__name__}: takes at most {len(names)} positional "
                                 f"parameters ({', '.join(names)}), got {len(args)}")
        values = dict(zip(names, args))
        for key, value in kwargs.items():
            if key not in cls._params:
                raise ParameterError(f"{cls.__name__}: unknown parameter '{key}'."
                                     + did_you_mean(key, names))
            if key in values:
                raise ParameterError(f"{cls.__name__}: parameter '{key}' given twice")
            values[key] = value
        for name, param in cls._params.items():
            if name in values:
                value = param.convert(values[name], cls.__name__)
            elif param.required:
                raise ParameterError(f"{cls.__name__}: missing required parameter '{name}' "
                                     f"({param.doc})")
            else:
                value = param.convert(param.default, cls.__name__)
            setattr(self, name, value)
        self.input_ports: list[InputPort] = []
        self.output_ports: list[OutputPort] = []
        self._port_names: set[str] = set()
        self.continuous_state: StateDecl | None = None
        self.discrete_state: StateDecl | None = None
        self.declared_rate: SampleTime = INHERITED
        self.zero_crossing: ZeroCrossingDecl | None = None
        self.mode_state: StateDecl | None = None
        self.time_events = False
        self.zero_crossings_enabled = True   # an engine setting, set by Diagram.add
        self.logs: list[tuple[str, str, int]] = []
        self.caches: list[CacheDecl] = []
        self.kernels: dict[str, Kernel] = {}
        self.check()
        self.setup()

    # ---- hooks for subclasses -------------------------------------------------------
    def check(self) -> None:
        """Cross-parameter validation; call `self.fail(param, message)` on bad values."""

    def setup(self) -> None:
        """Declare ports, states, sample time and zero crossings."""

    # ---- declarations ---------------------------------------------------------------
    def add_input(self, name: str, shape: ShapeSpec = None, doc: str = "",
                  unit: str = "") -> None:
        """Declare an input port (shape None: any, inferred from the source)."""
        self._check_new_port(name, self.input_ports, "inputs")
        self.input_ports.append(InputPort(name, shape, doc, unit))

    def add_output(self, name: str, shape: ShapeSpec = None,
                   feedthrough: bool | Sequence[str] = True, calc: Callable | None = None,
                   doc: str = "", unit: str = "") -> None:
        """Declare an output port.

        shape: tuple, the name of an input to copy, a callable of the input shapes, or
        None (the first input's shape, or () for a block without inputs).
        feedthrough: True (all inputs), False (none) or the names of the inputs read.
        calc: a callable (t, u, x, d) computing this port alone, else `outputs` does.
        """
        self._check_new_port(name, self.output_ports, "outputs")
        self.output_ports.append(OutputPort(name, shape, feedthrough, calc, doc, unit))

    def add_continuous_state(self, initial: Any, shape: ShapeSpec = None) -> None:
        """Declare the continuous state and its initial value (broadcast to `shape`)."""
        self.continuous_state = StateDecl(initial, shape)
        if self.declared_rate.is_inherited:
            self.declared_rate = CONTINUOUS

    def add_discrete_state(self, initial: Any, shape: ShapeSpec = None) -> None:
        """Declare the discrete/work state (updated only by `update` and `event`)."""
        self.discrete_state = StateDecl(initial, shape)

    def add_modes(self, initial: Any, shape: ShapeSpec = None) -> None:
        """Declare modes (held through solver steps, decided by `modes()` at major steps;
        see point 6 of the contract). Callbacks then receive them as a fifth argument."""
        self.mode_state = StateDecl(initial, shape)

    def add_time_events(self) -> None:
        """Declare switching instants known in advance (`next_time_event`)."""
        self.time_events = True

    def set_sample_time(self, sample_time: SampleTime | float | Sequence[float],
                        name: str = "sample_time") -> None:
        """Set the block's rate from a SampleTime, a period or `[period, offset]`."""
        self.declared_rate = as_sample_time(sample_time, type(self).__name__, name)

    def add_zero_crossings(self, count: int | str | Callable[..., int] = 1,
                           directions: Any = "either") -> None:
        """Declare zero-crossing signals: count (int, input name or callable of the input
        shapes) and directions ('rising', 'falling', 'either'; one for all, a list, or a
        callable of the input shapes giving the list)."""
        self.zero_crossing = ZeroCrossingDecl(count, directions)

    def add_cache(self, name: str, compute: Callable, used_by: Sequence[str]) -> None:
        """Declare a per-evaluation cache entry (Drake's): one expensive computation that
        several callbacks share. `compute(t, u, x, d)` (with `m` if the block has modes)
        runs at most once per evaluation of the model, and its value is passed as one
        more argument, after the usual ones, to each callback named in `used_by`: an
        output declared with its own `calc` (by name), "outputs" (the block's `outputs`)
        or "derivatives". It may read only the inputs each user feeds through from. The
        value lives for one evaluation only, in the run's frame: nothing is kept."""
        known = {p.name for p in self.output_ports if p.calc is not None} | {
            "outputs", "derivatives"}
        for user in used_by:
            if user not in known:
                raise ParameterError(f"{type(self).__name__}: cache '{name}' is used by "
                                     f"'{user}', which is not an output with its own calc "
                                     f"(declare it first), 'outputs' or 'derivatives'")
        self.caches.append(CacheDecl(name, compute, used_by))

    def add_kernel(self, callback: str, function: Callable, *params: Any) -> None:
        """Compute `callback` ("outputs", "derivatives", "update", "zero_crossings" or
        "modes") by the pure function `function(<the callback's arguments>, *params)`:
        one implementation for the normal and the accelerated mode (point 11)."""
        if callback not in KERNEL_CALLBACKS:
            raise ParameterError(f"{type(self).__name__}: add_kernel: '{callback}' is not "
                                 f"one of {', '.join(KERNEL_CALLBACKS)}")
        self.kernels[callback] = Kernel(function, *params)

    def cache_user(self, ports: Sequence[int]) -> str:
        """The name a cache entry's `used_by` gives the task computing output `ports`."""
        port = self.output_ports[ports[0]]
        return "outputs" if port.calc is None else port.name

    def cache_args(self, user: str, t: float, u: tuple, x: Value | None, d: Value | None,
                   *m: Value) -> tuple:
        """The cache values callback `user` receives, computed afresh (for callers outside
        the generated hot path: a loop solver, linearisation)."""
        return tuple(c.compute(t, u, x, d, *m) for c in self.caches if user in c.used_by)

    def add_log(self, input_name: str, name: str, decimation: int = 1) -> None:
        """Ask the engine to record input `input_name` in the Result as `name`."""
        self.logs.append((input_name, name, int(decimation)))

    def fail(self, param: str, message: str) -> NoReturn:
        """Raise a ParameterError naming this block type and `param`."""
        raise ParameterError(f"{type(self).__name__}: parameter '{param}' {message}")

    def _check_new_port(self, name: str, ports: list, what: str) -> None:
        if len(ports) >= MAX_PORTS:
            raise ParameterError(f"{type(self).__name__}: more than {MAX_PORTS} {what} "
                                 "(the limit of ports a block may have)")
        if name in self._port_names:
            raise ParameterError(f"{type(self).__name__}: port '{name}' declared twice")
        self._port_names.add(name)

    # ---- callbacks (override what applies) --------------------------------------
    def outputs(self, t: float, u: tuple, x: Value | None, d: Value | None, *more: Any) -> Any:
        if "outputs" in self.kernels:
            return self.kernels["outputs"](t, u, x, d, *more)
        raise NotImplementedError(f"{type(self).__name__} declares outputs but no outputs()")

    def derivatives(self, t: float, u: tuple, x: Value | None, d: Value | None,
                    *more: Any) -> Value:
        if "derivatives" in self.kernels:
            return self.kernels["derivatives"](t, u, x, d, *more)
        raise NotImplementedError(f"{type(self).__name__} declares a continuous state "
                                  f"but no derivatives()")

    def update(self, t: float, u: tuple, x: Value | None, d: Value | None,
               *m: Value) -> Value | None:
        if "update" in self.kernels:
            return self.kernels["update"](t, u, x, d, *m)
        return None

    def zero_crossings(self, t: float, u: tuple, x: Value | None,
                       d: Value | None, *m: Value) -> Value:
        if "zero_crossings" in self.kernels:
            return self.kernels["zero_crossings"](t, u, x, d, *m)
        raise NotImplementedError(f"{type(self).__name__} declares zero crossings "
                                  f"but no zero_crossings()")

    def event(self, t: float, u: tuple, x: Value | None, d: Value | None,
              *m_fired: Any) -> tuple[Value | None, Value | None]:
        """(new x, new d) after the signals `fired` crossed (modes, if any, before it)."""
        return None, None

    def initial_conditions(self, t: float, u: tuple, x: Value | None,
                           d: Value | None) -> tuple[Value | None, Value | None]:
        return None, None

    def has_initial_conditions(self) -> bool:
        return type(self).initial_conditions is not Block.initial_conditions

    def jacobian(self, t: float, u: tuple, x: Value | None,
                 d: Value | None) -> tuple | None:
        """The exact (A, B, C, D) at a point (see the contract), or None: differentiate."""
        return None

    def solver_jacobian(self) -> bool:
        """True: the implicit solvers join the blocks' Jacobians (see the contract)."""
        return False

    def linear_delay(self) -> float | None:
        """τ (s) if out(t) = in(t − τ) (a pure delay), else None."""
        return None

    def running_state(self, d: Value) -> Value:
        """The discrete/work state on the block's running branch (see the contract)."""
        return d

    def modes(self, t: float, u: tuple, x: Value | None, d: Value | None,
              m: Value) -> Value:
        """The modes decided at the instant, from the held modes m (blocks with modes)."""
        if "modes" in self.kernels:
            return self.kernels["modes"](t, u, x, d, m)
        return m

    def shape_kernels(self, input_shapes: tuple) -> dict[str, Kernel]:
        """Kernels that depend on the input shapes (point 11), for a block whose equations
        do not fix its kernels' types at setup (a Mux of scalars or of vectors): "outputs"
        for the outputs, or an output port's name for a port computed by its own kernel.
        The compiler asks once the shapes are known; default none."""
        return {}

    def next_time_event(self, t: float) -> float:
        """The first known switching instant strictly after t (s); inf if none."""
        return float("inf")

    # ---- introspection ---------------------------------------------------------------
    @classmethod
    def parameter_specs(cls) -> Mapping[str, Param]:
        """The declared parameters by name, in declaration order (read-only)."""
        return MappingProxyType(cls._params)

    @classmethod
    def description(cls) -> str:
        """The first sentence of the class docstring, whole even where it runs over
        several lines (up to its first blank line)."""
        doc = (cls.__doc__ or "").strip()
        paragraph = " ".join(doc.split("\n\n", 1)[0].split())
        # a sentence ends at . ! or ? before a capital, a backquote or the end
        end = re.search(r"[.!?](?=\s+[A-Z`(]|$)", paragraph)
        return paragraph[:end.end()] if end else paragraph

    def params(self) -> dict[str, Any]:
        """The block's parameter values by name."""
        return {name: getattr(self, name) for name in type(self)._params}

    def with_params(self, **changes: Any) -> Block:
        """A new block of the same type with some parameters changed."""
        values = self.params()
        values.update(changes)
        return type(self)(**values)

    def has_update(self) -> bool:
        return "update" in self.kernels or type(self).update is not Block.update

    def has_modes(self) -> bool:
        return self.mode_state is not None

    def input_names(self) -> list[str]:
        return [p.name for p in self.input_ports]

    def output_names(self) -> list[str]:
        return [p.name for p in self.output_ports]

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={_short(v)}" for k, v in self.params().items()
                         if not callable(v))
        return f"{type(self).__name__}({args})"


def _short(value: Any) -> str:
    text = repr(value.tolist()) if isinstance(value, np.ndarray) else repr(value)
    return text if len(text) <= 30 else text[:27] + "..."

