"""Write a Model's hot path as numba-compilable source (the accelerated mode).

The same passes as `blocksim/compiler/codegen.py` (whose writer this extends), as
functions of arrays instead of closures over a run context:

    minor(t, x, D, M, H, P, FB) -> dx/dt
    major(t, x, hits, decide, D, M, H, P, FB) -> (the signals by id, dx/dt); with
        `decide` the blocks' modes are decided and stored in M (one function for the
        normal mode's three major passes: a third of the compile time)
    crossings(t, x, Z, D, M, H, P, FB) -> the zero-crossing signals (Z: the signals they read)
    minor_columns(t, X, D, M, H, P, FB) -> dx/dt at each column of X

D, M: the discrete/work states and modes; H: every signal's held value, flat (`layout`);
P: the kernels' parameters, numbers in one flat array P[0] (the code holds their
positions, not their values), so models that differ only in values share the compiled
code; FB: the run's fallback table (fallback.py). minor and major raise FloatingPointError
when a value they return is not finite, so the context evaluates that pass again in the
normal mode (context.py): a kernel may give inf where the normal mode's Python raises
(10.0 ** 400.0), and the normal mode must decide. Each kernel is a
global `K<n>`; a callback without one is called back through `numba.objmode`. An input
an output does not feed through from arrives as `NA` (0.0) in a kernel.
"""

from __future__ import annotations

import numpy as np

from ..compiler.algebraic import LoopSolver
from ..compiler.codegen import _state_expr, _Writer, write_major, write_minor
from .fallback import Entry, type_name
from .kernels import kernel_of

# times a time-only block's output is kept for: radau's three stage times and one more
# (its Newton iterations revisit all three; a step end, a Jacobian's time)
TIME_SLOTS = 4


class NotCompilable(Exception):
    """The model uses something the accelerated mode cannot compile (the reason)."""


def held_layout(model):
    """(offsets, total size) of every signal's slot in the flat held array H."""
    offsets, n = [], 0
    for sig in model.signals:
        offsets.append(n)
        n += sig.size
    return offsets, n


class Program:
    """What the writers collect for one module: the kernel globals, the parameter
    slots (P) and the fallback entries (made per run context)."""

    def __init__(self, model):
        self.model = model
        self.offsets, self.held_size = held_layout(model)
        self.kernels: dict = {}          # function -> global name
        self.flat: list = []             # P[0], the numeric parameters
        self.params: list = []           # P[1:], the others
        self.slots: dict = {}            # id(Kernel) -> its parameters' expressions
        self.bound: list = []
        self.fallbacks: list = []        # (label, maker(weakref to the context) -> Entry)
        self.time_slots: dict = {}       # block index -> (H offset, output size)

    def time_slot(self, cb, size) -> int:
        """The offset in H (past every signal's) of the block's last TIME_SLOTS
        evaluations: the slot to write next, then each evaluation's time (NaN until the
        first: `clear_time_slots`) and its output's `size` numbers."""
        if cb.index not in self.time_slots:
            self.time_slots[cb.index] = (self.held_size, size)
            self.held_size += 1 + TIME_SLOTS * (1 + size)
        return self.time_slots[cb.index][0]

    def clear_time_slots(self, H) -> None:
        """No time evaluated yet in the held values H."""
        for a, size in self.time_slots.values():
            H[a] = 0.0
            H[a + 1:a + 1 + TIME_SLOTS * (1 + size):1 + size] = np.nan

    def kernel_name(self, function) -> str:
        if function not in self.kernels:
            self.kernels[function] = f"K{len(self.kernels)}"
        return self.kernels[function]

    def param_exprs(self, kernel) -> list[str]:
        """The expressions of `kernel`'s parameters in the generated code (one set per
        Kernel, shared by every pass): numbers, bools and float arrays (and tuples of
        them) are read from the flat array P[0] — one argument, cheap to pass in —, any
        other value is a slot of its own, P[k]."""
        if id(kernel) not in self.slots:
            self.slots[id(kernel)] = [self._expr(v) for v in kernel.params]
            self.bound.append(kernel)   # keeps id() unique while the program lives
        return self.slots[id(kernel)]

    def _expr(self, value) -> str:
        flat, i = self.flat, len(self.flat)
        if isinstance(value, tuple):
            parts = [self._expr(v) for v in value]
            return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
        if isinstance(value, (bool, np.bool_)):
            flat.append(float(value))
            return f"(P[0][{i}] != 0.0)"
        if isinstance(value, (int, np.integer)) and abs(int(value)) < 2 ** 53:
            flat.append(float(value))
            return f"int(P[0][{i}])"
        if isinstance(value, (float, np.floating)):
            flat.append(float(value))
            return f"P[0][{i}]"
        if isinstance(value, np.ndarray) and value.dtype == np.float64 and value.ndim:
            flat.extend(value.ravel().tolist())
            view = f"P[0][{i}:{i + value.size}]"
            return view if value.ndim == 1 else f"{view}.reshape({value.shape})"
        self.params.append(value)
        return f"P[{len(self.params)}]"

    def param_tuple(self) -> tuple:
        """P: the flat array, then the other values."""
        return (np.array(self.flat, dtype=float), *self.params)

    def fallback_labels(self) -> list[str]:
        return list(dict.fromkeys(label for label, _ in self.fallbacks))


class AcceleratedWriter(_Writer):
    def __init__(self, program: Program):
        super().__init__(program.model, checked=False)
        self.program = program
        self.compiled_calls = True
        self.missing: dict = {}   # the inputs the last u_tuple left out: index -> Unavailable
        self.fallback_names: set = set()
        self.runtime_decide = False

    # ---- values ---------------------------------------------------------------------
    def u_tuple(self, cb, feedthrough) -> str:
        parts, self.missing = [], {}
        for i, (port, sid) in enumerate(zip(cb.block.input_ports, cb.inputs)):
            if feedthrough is None or i in feedthrough:
                parts.append(f"s{sid}")
            else:
                parts.append("NA")
                self.missing[i] = self.ns[self.const(
                    "NA", _unavailable(f"input '{cb.path}.{port.name}'"))]
        return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"

    def task(self, task, done, copy_d, indent):
        """As the normal writer's; the output of a block that depends on the time alone
        (`time_only`) is computed once per time: its last TIME_SLOTS times and values are
        kept in H, so the passes at one time (an implicit method's Jacobian columns, the
        Newton iterations at its stages' times, a stage and the step end) evaluate it
        once. The same kernel at the same time: the same bits."""
        if not time_only(self.model, task):
            return super().task(task, done, copy_d, indent)
        cb, (sid,) = task.block, task.signals
        shape = self.model.signals[sid].shape
        size = self.model.signals[sid].size
        a = self.program.time_slot(cb, size)
        reshape = "" if len(shape) <= 1 else f".reshape({shape})"
        for k in range(TIME_SLOTS):
            b = a + 1 + k * (1 + size)
            self.emit(f"{'if' if k == 0 else 'elif'} H[{b}] == t:", indent)
            if shape == ():
                self.emit(f"s{sid} = H[{b + 1}]", indent + 1)
            else:   # a copy: the signals a pass returns must not change with a later pass
                self.emit(f"s{sid} = H[{b + 1}:{b + 1 + size}]{reshape}.copy()", indent + 1)
        self.emit("else:", indent)
        super().task(task, done, copy_d, indent + 1)
        slot = f"slot{cb.index}"
        self.emit(f"{slot} = {a + 1} + int(H[{a}]) * {1 + size}", indent + 1)
        self.emit(f"H[{a}] = (H[{a}] + 1.0) % {TIME_SLOTS}.0", indent + 1)
        self.emit(f"H[{slot}] = t", indent + 1)
        if shape == ():
            self.emit(f"H[{slot} + 1] = s{sid}", indent + 1)
        else:
            self.emit(f"H[{slot} + 1:{slot} + {1 + size}] = asarray(s{sid}, dtype=float64)"
                      f".ravel()", indent + 1)

    def held(self, sid) -> str:
        """The held value of signal `sid`, read from H."""
        return _state_expr("H", self.program.offsets[sid], self.model.signals[sid].shape, True)

    def hold(self, sid, indent):
        a = self.program.offsets[sid]
        sig = self.model.signals[sid]
        if sig.shape == ():
            self.emit(f"H[{a}] = s{sid}", indent)
        else:
            self.emit(f"H[{a}:{a + sig.size}] = asarray(s{sid}, dtype=float64).ravel()", indent)

    def mode_update(self, cb, feedthrough, indent):
        """As the normal writer's; in `major` (runtime_decide) the pass decides and stores
        the modes only when its argument `decide` is true, so one compiled function
        serves the passes that hold the modes and those that decide them."""
        if not self.runtime_decide:
            return super().mode_update(cb, feedthrough, indent)
        if cb.index in self.modes_done or not cb.m_size:
            return
        self.modes_done.add(cb.index)
        if cb.modes_at_instant:   # decided at every evaluation, stored at a deciding one
            self.decide_modes(cb, feedthrough, indent)
            self.emit("if decide:", indent)
            self.store_mode(cb, indent + 1)
            return
        self.emit("if decide:", indent)
        self.decide_modes(cb, feedthrough, indent + 1)
        self.store_mode(cb, indent + 1)

    def store_mode(self, cb, indent):
        a, i = cb.m_start, cb.index
        if cb.m_shape == ():
            self.emit(f"M[{a}] = m{i}", indent)
        else:
            self.emit(f"M[{a}:{a + cb.m_size}] = ravel(m{i})", indent)
        self.emit(f"m{i} = {_state_expr('M', a, cb.m_shape, True)}", indent)

    # ---- calls ------------------------------------------------------------------------
    def callee(self, prefix, callback):
        """A kernel: its global and its parameters from P; else a fallback (call())."""
        kernel = kernel_of(callback)
        if kernel is None:
            name = self.const(prefix, callback)
            self.fallback_names.add(name)
            return name, ""
        name = self.program.kernel_name(kernel.function)
        return name, "".join(", " + e for e in self.program.param_exprs(kernel))

    def call(self, targets, fn, args, where, sids, indent, inputs=""):
        callback = self.ns.get(fn)
        if fn not in self.fallback_names and not isinstance(callback, LoopSolver):
            self.emit(f"{targets} = {fn}({args})", indent)
            return
        names = [n.strip() for n in targets.split(",") if n.strip()]
        shapes = [self.target_shape(n) for n in names]
        index = len(self.program.fallbacks)
        missing = dict(self.missing)
        if isinstance(callback, LoopSolver):
            args = args.replace(", C", "")
            self.program.fallbacks.append((where, lambda ctx, s=callback, sh=shapes: Entry(
                lambda t, x, ext: s(t, x, ext, ctx()), sh)))
        else:
            declared = shapes[0] if "," not in targets else shapes
            self.program.fallbacks.append((where, lambda ctx, f=callback, sh=declared, m=missing:
                                           Entry(f, sh, m)))
        # fresh names out of the object-mode block (numba refuses a name both read in it
        # and annotated, as a mode is)
        temps = [f"fb{index}_{j}" for j in range(len(names))]
        types = ", ".join(f"{n}='{type_name(s)}'" for n, s in zip(temps, shapes))
        unpacked = ", ".join(temps) + ("," if "," in targets and len(temps) == 1 else "")
        self.emit(f"with objmode({types}):", indent)
        self.emit(f"{unpacked} = fallback(FB, {index}, {args})", indent + 1)
        self.emit(f"{targets} = {unpacked}", indent)

    def target_shape(self, name):
        """The shape of a generated local: s<signal>, m<block>, dx<block>, z<block>."""
        if name.startswith("k"):
            cb = self.model.blocks[int(name[1:].split("_")[0])]
            raise NotCompilable(f"block {cb.label}: a cache entry without a kernel (the "
                                f"compiled code cannot know its value's type)")
        number = int(name.lstrip("sdxmz"))
        if name.startswith("s"):
            return self.model.signals[number].shape
        cb = self.model.blocks[number]
        if name.startswith("dx"):
            return cb.x_shape
        if name.startswith("z"):
            return (cb.zc_size,)
        return cb.m_shape


def time_only(model, task) -> bool:
    """Whether the task's one output is a compiled function of the time and parameters
    alone: a continuous block without inputs, states, modes, zero crossings, caches or
    time events, outside any conditional subsystem (a sea state, a Sine, a Clock)."""
    cb = task.block
    return (len(task.signals) == 1 and not cb.inputs and not cb.x_size and not cb.d_size
            and not cb.m_size and not cb.zc_size and cb.rate.is_continuous
            and not cb.block.caches and not cb.block.time_events
            and model.contexts.guard(cb) is None and kernel_of(task.calc) is not None)


def _unavailable(where):
    from ..block import Unavailable
    return Unavailable(where)


def generate_minor(program):
    w = AcceleratedWriter(program)
    write_minor(w, "def minor(t, x, D, M, H, P, FB):")
    assert w.lines[-1] == "    return dx"
    w.lines[-1:] = _finite_or_raise(["dx.sum()"])
    w.emit("return dx")
    return "\n".join(w.lines)


def _finite_or_raise(values) -> list[str]:
    """Lines raising FloatingPointError unless every value (numbers or arrays) is
    finite: their sum times 0 is 0 then, NaN otherwise (one addition per value, no
    nesting however many values)."""
    lines = ["    finite = 0.0"]
    lines += [f"    finite += {v} * 0.0" for v in values]
    return lines + ["    if finite != 0.0:",
                    "        raise FloatingPointError('a value is not finite')"]


def generate_major(program):
    """As codegen.generate_major, all its variants in one: `hits[r]` for discrete rate r,
    hits[-1] for constants; `decide`: decide and store the modes; returns (the signals,
    dx/dt)."""
    model = program.model
    w = AcceleratedWriter(program)
    w.store_modes = w.runtime_decide = True
    done = write_major(w, "def major(t, x, hits, decide, D, M, H, P, FB):")
    signals = "(" + "".join(f"s{s.id}, " for s in model.signals) + ")"
    w.derivatives(done)
    # a kernel's vector output may be a tuple (a hydraulic chamber's cavities)
    w.lines += _finite_or_raise([f"s{s.id}" if s.shape == () else
                                 f"asarray(s{s.id}, dtype=float64).sum()"
                                 for s in model.signals] + ["dx.sum()"])
    w.emit(f"return {signals}, dx")
    return "\n".join(w.lines)


def generate_minor_columns() -> str:
    """dx/dt at each column of X (n × k), in one call: scipy's vectorised RHS, through
    which its implicit methods take their finite-difference Jacobian (num_jac, as in the
    normal mode, so both modes step alike)."""
    return "\n".join([
        "def minor_columns(t, X, D, M, H, P, FB):",
        "    F = np.empty_like(X)",
        "    for j in range(X.shape[1]):",
        "        F[:, j] = minor(t, X[:, j].copy(), D, M, H, P, FB)",
        "    return F"])


def crossing_inputs(model) -> list[int]:
    """The signals the zero-crossing function reads, in the order of its Z argument."""
    return list(dict.fromkeys(sid for cb in model.zc_blocks for sid in cb.inputs))


def generate_crossings(program):
    model = program.model
    w = AcceleratedWriter(program)
    w.emit("def crossings(t, x, Z, D, M, H, P, FB):", 0)
    for j, sid in enumerate(crossing_inputs(model)):
        w.emit(f"s{sid} = Z[{j}]")
    w.emit(f"g = empty({model.n_zero_crossings})")
    done = set()
    for cb in model.zc_blocks:
        w.state_reads(cb, done, True, 1)
        fn, tail = w.callee("z", cb.block.zero_crossings)
        a, b = cb.zc_start, cb.zc_start + cb.zc_size
        w.call(f"z{cb.index}", fn, w.args(cb, None) + tail, f"block {cb.label} zero crossings",
               (), 1)
        w.emit(f"g[{a}:{b}] = asarray(z{cb.index}, dtype=float64).ravel()")
    w.emit("return g")
    return "\n".join(w.lines)


def generate_pack(signals, target="R", row=None, value="S[{}]") -> list[str]:
    """Lines writing the chosen signals S[id] (or `value` formatted with each id) into
    the 1-D array `target`, or into its row `row` (an expression) if it is 2-D."""
    lines, offset = [], 0
    at = f"{target}[" if row is None else f"{target}[{row}, "
    for sig in signals:
        v = value.format(sig.id)
        if sig.shape == ():
            lines.append(f"{at}{offset}] = {v}")
        else:
            lines.append(f"{at}{offset}:{offset + sig.size}] = "
                         f"asarray({v}, dtype=float64).ravel()")   # or a tuple
        offset += sig.size
    return lines


def module_header() -> list[str]:
    return ["import numpy as np",
            "from numba import njit, objmode",
            "from numpy import empty, ravel, asarray, float64, isfinite",
            "from blocksim.accelerated.fallback import call as fallback",
            "NA = 0.0"]

