"""Generate the model's hot path: flat Python functions over pre-bound calls.

Each is generated once per Model as a binder `bind(C)` that returns the function for the
run context C (`blocksim/compiler/context.py`): H, D, M and MC below are C's arrays.

`minor(t, x) -> dx/dt` evaluates only the output tasks the derivatives depend on, in
sorted order, with every signal a local variable; `major(t, x, hits) -> signals`
evaluates all of them (discrete ones only at their hits) and keeps held outputs. Both
read the blocks' modes from M, held; the variant `major(..., modes=True)` decides each
block's modes (`Block.modes`) just before its outputs, stores them in M and, for each
block whose modes changed, appends (offset, old modes) to MC (so they can be
restored). Blocks with zero crossings off decide their modes at every evaluation
instead, without storing them outside a mode-deciding pass. The source holds only
engine-made identifiers (s3, c2, ...): nothing from a user or a file is ever compiled.
A block inside a conditional subsystem is guarded by its flags in D (contexts.py):
computed while it runs, else read from H; its derivatives 0 while it is off.
The `checked` variant wraps every call to name the block that fails and checks each
value's shape and finiteness: it runs at initialisation and to diagnose a failure,
never in the loop.
"""

from __future__ import annotations

import functools
import itertools
import linecache

import numpy as np

from ..block import Unavailable, callback_kernel

_counter = itertools.count()


def _state_expr(name: str, start: int, shape, copy: bool) -> str:
    if shape == ():
        return f"{name}[{start}]"
    size = int(np.prod(shape, dtype=int))
    expr = f"{name}[{start}:{start + size}]"
    if len(shape) > 1:
        expr += f".reshape({tuple(shape)})"
    return expr + (".copy()" if copy else "")


class _Writer:
    def __init__(self, model, checked: bool):
        self.model, self.checked = model, checked
        self.ns = {"np": np, "array": np.array, "ravel": np.ravel, "empty": np.empty,
                   "store": _store}
        self.lines: list[str] = []
        self.store_modes = False   # a pass that decides and stores modes
        self.modes_done: set = set()
        self.caches_done: set = set()   # cache entries already computed in this pass
        self.compiled_calls = False     # True in the accelerated mode's writer

    def held(self, sid) -> str:
        """How the generated code reads signal `sid`'s held value."""
        return f"H[{sid}]"

    def hold(self, sid, indent: int) -> None:
        """Keep signal `sid`'s value as its held one (a discrete output at its hit)."""
        self.emit(f"H[{sid}] = array(s{sid}, dtype=float)", indent)

    def emit(self, text: str, indent: int = 1):
        self.lines.append("    " * indent + text)

    def const(self, prefix: str, value) -> str:
        name = f"{prefix}{len(self.ns)}"
        self.ns[name] = value
        return name

    def callee(self, prefix: str, callback) -> tuple[str, str]:
        """(name, tail) to call `callback` as `name(<its arguments><tail>)`: a kernel's
        function directly with its parameters as constants (no extra Python frame),
        else the callback itself."""
        kernel = callback_kernel(callback)
        if kernel is None:
            return self.const(prefix, callback), ""
        return self.const(prefix, kernel.function), "".join(
            ", " + self.const("p", value) for value in kernel.params)

    def state_reads(self, cb, done: set, copy_d: bool, indent: int):
        if cb.index in done:
            return
        done.add(cb.index)
        if cb.x_shape is not None:
            self.emit(f"x{cb.index} = {_state_expr('x', cb.x_start, cb.x_shape, False)}", indent)
        if cb.d_shape is not None:
            self.emit(f"d{cb.index} = {_state_expr('D', cb.d_start, cb.d_shape, copy_d)}", indent)
        if cb.m_shape is not None:
            self.emit(f"m{cb.index} = {_state_expr('M', cb.m_start, cb.m_shape, True)}", indent)

    def mode_update(self, cb, feedthrough, indent):
        """Decide the block's modes here (before its outputs), storing them in a
        mode-deciding pass; blocks without zero crossings decide them in every pass."""
        if cb.index in self.modes_done or not cb.m_size:
            return
        if not (self.store_modes or cb.modes_at_instant):
            return
        self.modes_done.add(cb.index)
        self.decide_modes(cb, feedthrough, indent)
        if not self.store_modes:
            return
        self.store_mode(cb, indent)

    def decide_modes(self, cb, feedthrough, indent):
        """m<i> = the block's modes decided here: its `modes` callback, or for a Merge the
        input whose driving conditional subsystem runs now (contexts.py), else held."""
        guards = self.model.contexts.merge_guards(cb)
        if guards is not None:
            for k, guard in enumerate(guards):
                self.emit(f"if {guard}:", indent)
                self.emit(f"m{cb.index} = {float(k)!r}", indent + 1)
            return
        fn, tail = self.callee("mu", cb.block.modes)
        self.call(f"m{cb.index}", fn, self.args(cb, feedthrough) + tail,
                  f"block {cb.label} modes", (), indent)

    def store_mode(self, cb, indent):
        """Store the decided modes m<i> in M, noting the old ones in MC if they changed."""
        a, i = cb.m_start, cb.index
        if cb.m_shape == ():
            self.emit(f"if m{i} != M[{a}]:", indent)
            self.emit(f"MC.append(({a}, M[{a}]))", indent + 1)
            self.emit(f"M[{a}] = m{i}", indent + 1)
            self.emit(f"m{i} = M[{a}]", indent + 1)
        else:
            self.emit(f"store(M, {a}, {a + cb.m_size}, m{i}, MC)", indent)
            self.emit(f"m{i} = {_state_expr('M', a, cb.m_shape, True)}", indent)

    def cache_values(self, cb, user, feedthrough, indent) -> str:
        """', k3_0' for the cache entries callback `user` receives (Block.add_cache), each
        computed the first time the pass needs it: a local of this one evaluation."""
        names = []
        for j, entry in enumerate(cb.block.caches):
            if user not in entry.used_by:
                continue
            name = f"k{cb.index}_{j}"
            if name not in self.caches_done:
                self.caches_done.add(name)
                fn, tail = self.callee("kc", entry.compute)
                self.call(name, fn, self.args(cb, feedthrough) + tail,
                          f"block {cb.label} cache {entry.name}", (), indent,
                          self.inputs(cb, feedthrough) if self.checked else "")
            names.append(name)
        return "".join(", " + name for name in names)

    def remaining_modes(self, items, indent=1):
        """Modes of continuous blocks none of whose outputs feed through: after every
        output of the pass, with all inputs."""
        for cb in self.model.mode_blocks:
            if cb.index in self.modes_done or not cb.rate.is_continuous:
                continue
            if not all(s in items for s in cb.inputs):
                continue
            self.state_reads(cb, self.reads, True, indent)
            guard = self.model.contexts.guard(cb)
            if guard is not None:   # inside a conditional subsystem: only while it runs
                self.emit(f"if {guard}:", indent)
                self.emit("pass", indent + 1)   # (this pass may decide none of its modes)
            self.mode_update(cb, None, indent + (guard is not None))

    def inputs(self, cb, feedthrough) -> str:
        """For messages: the ports' names and the input tuple, 'N3, (s1, s2)'."""
        return f"{self.const('N', tuple(cb.block.input_names()))}, {self.u_tuple(cb, feedthrough)}"

    def u_tuple(self, cb, feedthrough) -> str:
        parts = []
        for i, (port, sid) in enumerate(zip(cb.block.input_ports, cb.inputs)):
            if feedthrough is None or i in feedthrough:
                parts.append(f"s{sid}")
            else:
                parts.append(self.const("NA", Unavailable(f"input '{cb.path}.{port.name}'")))
        return "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"

    def args(self, cb, feedthrough) -> str:
        u = self.u_tuple(cb, feedthrough)
        x = f"x{cb.index}" if cb.x_shape is not None else "None"
        d = f"d{cb.index}" if cb.d_shape is not None else "None"
        if cb.m_shape is not None:
            return f"t, {u}, {x}, {d}, m{cb.index}"
        return f"t, {u}, {x}, {d}"

    def call(self, targets: str, fn: str, args: str, where: str, sids, indent: int,
             inputs: str = "(), ()"):
        if not self.checked:
            self.emit(f"{targets} = {fn}({args})", indent)
            return
        self.emit("try:", indent)
        self.emit(f"{targets} = {fn}({args})", indent + 1)
        self.emit("except Exception as exc:", indent)
        self.emit(f"raise blame(exc, {where!r}, t, x, {inputs})", indent + 1)
        for sid in sids:
            self.emit(f"check(s{sid}, {sid}, t, x, {inputs})", indent)

    def task(self, task, done, copy_d, indent):
        cb = task.block
        self.state_reads(cb, done, copy_d, indent)
        if task.feedthrough or not cb.inputs:
            self.mode_update(cb, task.feedthrough, indent)
        fn, tail = self.callee("c", task.calc)
        sids = task.signals
        targets = ", ".join(f"s{s}" for s in sids) + ("," if len(sids) > 1 else "")
        if len(sids) > 1:
            targets = targets.rstrip(",")
        ports = ", ".join(cb.block.output_ports[p].name for p in task.ports)
        extra = (self.cache_values(cb, cb.block.cache_user(task.ports), task.feedthrough, indent)
                 if cb.block.caches else "")
        self.call(targets, fn, self.args(cb, task.feedthrough) + extra + tail,
                  f"block {cb.label} output {ports}",
                  sids, indent, self.inputs(cb, task.feedthrough) if self.checked else "")

    def loop(self, group, indent):
        from .algebraic import LoopSolver
        solvers = self.model.loop_solvers
        if id(group) not in solvers:
            solvers[id(group)] = LoopSolver(self.model, group, key=len(solvers))
        solver = solvers[id(group)]
        fn = self.const("L", solver)
        ext = ", ".join(f"s{s}" for s in solver.external)
        ext += "," if len(solver.external) == 1 else ""
        targets = ", ".join(f"s{s}" for s in solver.outputs)
        if len(solver.outputs) == 1:
            targets += ","
        names = ", ".join(f"'{b}'" for b in group.blocks)
        self.call(targets, fn, f"t, x, ({ext}), C", f"algebraic loop [{names}]", solver.outputs,
                  indent)

    def derivatives(self, done):
        """dx = every continuous block's derivatives, into a new array (0 for a block
        inside a conditional subsystem that does not run now: its states freeze)."""
        model, checked = self.model, self.checked
        self.emit(f"dx = empty({model.n_states})")
        for cb in model.blocks:
            if not cb.x_size:
                continue
            self.state_reads(cb, done, False, 1)
            a, b = cb.x_start, cb.x_start + cb.x_size
            target = f"dx[{a}]" if cb.x_shape == () else f"dx[{a}:{b}]"
            active = model.contexts.active(cb)
            if active is None:
                self.derivative(cb, target, checked, 1)
                continue
            saved = set(self.caches_done)   # a cache computed in the branch is no value after
            self.emit(f"if {active}:")
            self.derivative(cb, target, checked, 2)
            self.caches_done = saved
            self.emit("else:")
            self.emit(f"{target} = 0.0", 2)

    def derivative(self, cb, target, checked, indent):
        """target = block cb's derivatives."""
        fn, tail = self.callee("f", cb.block.derivatives)
        extra = self.cache_values(cb, "derivatives", None, indent) if cb.block.caches else ""
        value = f"{fn}({self.args(cb, None)}{extra}{tail})"
        if len(cb.x_shape) > 1:
            value = f"ravel({value})"
        if self.compiled_calls:   # the accelerated writer: every call through call()
            self.call(f"dx{cb.index}", fn, self.args(cb, None) + extra + tail,
                      f"block {cb.label} derivatives", (), indent)
            ravel = "ravel" if len(cb.x_shape) > 1 else ""
            self.emit(f"{target} = {ravel}(dx{cb.index})", indent)
        elif checked:
            inputs = self.inputs(cb, None)
            self.emit("try:", indent)
            self.emit(f"dx{cb.index} = {value}", indent + 1)
            self.emit("except Exception as exc:", indent)
            self.emit(f"raise blame(exc, {f'block {cb.label} derivatives'!r}, t, x, "
                      f"{inputs})", indent + 1)
            self.emit(f"check(dx{cb.index}, {-1 - cb.index}, t, x, {inputs})", indent)
            self.emit(f"{target} = dx{cb.index}", indent)
        else:
            self.emit(f"{target} = {value}", indent)

    def guarded_task(self, task, guard, done, copy_d, indent, hold):
        """A task inside a conditional subsystem: computed while its contexts run (at its
        hits, for a discrete one; every time, for one that runs at a trigger's edges),
        kept as its held value in a major pass (`hold`), else read from it."""
        model, cb = self.model, task.block
        self.state_reads(cb, done, copy_d, indent)   # before the branches: read in both
        saved = set(self.caches_done)   # a cache computed in a branch is no value after
        self.emit(f"if {guard}:", indent)
        if task.rate.is_discrete and not model.contexts.at_edges_only(cb):
            self.emit(f"if hits[{model.rate_index(task.rate)}]:", indent + 1)
            self.task(task, done, copy_d, indent + 2)
            for sid in task.signals:
                self.hold(sid, indent + 2)
            self.emit("else:", indent + 1)
            for sid in task.signals:
                self.emit(f"s{sid} = {self.held(sid)}", indent + 2)
        else:
            self.task(task, done, copy_d, indent + 1)
            if hold:
                for sid in task.signals:
                    self.hold(sid, indent + 1)
        self.caches_done = saved
        self.emit("else:", indent)
        for sid in task.signals:
            self.emit(f"s{sid} = {self.held(sid)}", indent + 1)

    def compile(self, name: str, bound: bool = True):
        """The function `name`; if `bound`, a binder `bind(C)` that makes it for the run
        context C, its H, D, M, MC read from C (closure variables: as fast as globals)."""
        lines = self.lines
        if bound:
            lines = (["def bind(C):",
                      "    H, D, M, MC = C.held_values, C.discrete, C.modes, C.mode_changed"]
                     + ["    " + line for line in lines] + [f"    return {name}"])
        source = "\n".join(lines) + "\n"
        if self.checked:
            self.ns["blame"] = self.model.blame
            self.ns["check"] = self.model.check_value
        exec(_code(source, f"{self.model.name} {name}"), self.ns)
        fn = self.ns["bind" if bound else name]
        fn.source = source
        return fn


@functools.lru_cache(maxsize=256)
def _code(source: str, label: str):
    """The code object of a generated pass, compiled once per source text: a study's
    members that differ only in values generate the same text (the values are in the
    namespace it runs in, never in the text), and Python's compile is most of the cost."""
    filename = f"<blocksim {label} {next(_counter)}>"
    linecache.cache[filename] = (len(source), None, source.splitlines(True), filename)
    return compile(source, filename, "exec")


def _cone(model, needed):
    """The items of the sorted order that the signals `needed` depend on, and the
    signals they read (`needed` grown)."""
    needed = set(needed)
    chosen = []
    for item in reversed(model.order):
        tasks = item.tasks if hasattr(item, "torn") else [item]
        if not any(s in needed for t in tasks for s in t.signals):
            continue
        if not hasattr(item, "torn") and not item.rate.is_continuous:
            continue  # held between hits: read from H
        chosen.append(item)
        for t in tasks:
            needed.update(t.block.inputs[i] for i in t.feedthrough)
    chosen.reverse()
    return chosen, needed


def _minor_cone(model):
    """The items of the sorted order that the derivatives depend on."""
    return _cone(model, {s for cb in model.blocks if cb.x_size for s in cb.inputs})


def write_cone(w, cone, needed) -> set:
    """The body computing `cone` (_cone's items and signals) into writer `w`, the
    signals it reads but does not compute read as held (`w.held(sid)`); returns the
    blocks whose states it read."""
    computed = {s for item in cone for t in (item.tasks if hasattr(item, "torn") else [item])
                for s in t.signals}
    for sid in sorted(needed - computed):
        w.emit(f"s{sid} = {w.held(sid)}")
    done = w.reads = set()
    for item in cone:
        if hasattr(item, "torn"):
            w.loop(item, 1)
            continue
        guard = w.model.contexts.guard(item.block)
        if guard is None:
            w.task(item, done, False, 1)
        else:
            w.guarded_task(item, guard, done, False, 1, hold=False)
    return done


def write_minor(w, header: str) -> None:
    """The minor pass's body into writer `w` (this module's, or the accelerated mode's,
    which says how a held signal is read: `w.held(sid)`)."""
    w.emit(header, 0)
    cone, needed = _minor_cone(w.model)
    done = write_cone(w, cone, needed)
    w.remaining_modes(needed)
    w.derivatives(done)
    w.emit("return dx")


def generate_minor(model, checked: bool = False):
    w = _Writer(model, checked)
    write_minor(w, "def minor(t, x):")
    return w.compile("minor")


def write_major(w, header: str) -> set:
    """The major pass's outputs into writer `w` (this module's, or the accelerated mode's:
    `w.held(sid)` reads a held signal, `w.hold(sid, indent)` keeps one): discrete tasks at
    their hits, held values between; returns the blocks whose states it read."""
    model = w.model
    w.emit(header, 0)
    done = w.reads = set()
    for item in model.order:
        if hasattr(item, "torn"):
            w.loop(item, 1)
            continue
        guard = model.contexts.guard(item.block)
        if guard is not None:   # inside a conditional subsystem (contexts.py)
            w.guarded_task(item, guard, done, True, 1, hold=True)
            continue
        rate = item.rate
        if rate.is_continuous:
            w.task(item, done, True, 1)
            continue
        r = -1 if rate.is_constant else model.rate_index(rate)
        w.emit(f"if hits[{r}]:")
        computed = set(w.caches_done)   # a cache computed at a hit is no value elsewhere
        w.task(item, set(done), True, 2)
        w.caches_done = computed
        for sid in item.signals:
            w.hold(sid, 2)
        w.emit("else:")
        for sid in item.signals:
            w.emit(f"s{sid} = {w.held(sid)}", 2)
    w.remaining_modes({s.id for s in model.signals})
    return done


def generate_major(model, checked: bool = False, derivatives: bool = False,
                   modes: bool = False):
    """major(t, x, hits): all signals as a list; hits[r] for discrete rate r, hits[-1]
    for constants (True at initialisation). With `derivatives`, (signals, dx/dt): one
    pass where a fixed-step run needs both. With `modes`, each block's modes are decided
    before its outputs and stored (a major step's pass); else they are held."""
    w = _Writer(model, checked)
    w.store_modes = modes
    done = write_major(w, "def major(t, x, hits):")
    signals = "[" + ", ".join(f"s{s.id}" for s in model.signals) + "]"
    if derivatives:
        w.derivatives(done)
        w.emit(f"return {signals}, dx")
    else:
        w.emit(f"return {signals}")
    return w.compile("major")


def generate_crossings(model):
    """crossings(t, x, S): the zero-crossing signals of every block, as one array, from
    the signals S of a pass at (t, x) and the held modes (so a block deciding its modes
    at every evaluation still sees its crossings at the major step that passed them)."""
    w = _Writer(model, False)
    w.emit("def crossings(t, x, S):", 0)
    w.emit(f"g = empty({model.n_zero_crossings})")
    done = set()
    for cb in model.zc_blocks:
        w.state_reads(cb, done, True, 1)
        fn, tail = w.callee("z", cb.block.zero_crossings)
        a, b = cb.zc_start, cb.zc_start + cb.zc_size
        w.emit(f"g[{a}:{b}] = {fn}({_args_from_list(cb)}{tail})")
    w.emit("return g")
    return w.compile("crossings")


def _args_from_list(cb) -> str:
    parts = [f"S[{sid}]" for sid in cb.inputs]
    u = "(" + ", ".join(parts) + ("," if len(parts) == 1 else "") + ")"
    x = f"x{cb.index}" if cb.x_shape is not None else "None"
    d = f"d{cb.index}" if cb.d_shape is not None else "None"
    m = f", m{cb.index}" if cb.m_shape is not None else ""
    return f"t, {u}, {x}, {d}{m}"


def _store(M, a, b, value, changes):
    """Write modes M[a:b] = value, noting (a, the old values) in `changes` if they differ."""
    flat = np.ravel(value)
    if not np.array_equal(M[a:b], flat):
        changes.append((a, M[a:b].copy()))
        M[a:b] = flat


def generate_pack(model, signals):
    """pack(S, row): copy the chosen signals' values into a flat float row."""
    w = _Writer(model, False)
    w.emit("def pack(S, row):", 0)
    offset = 0
    for sig in signals:
        if sig.shape == ():
            w.emit(f"row[{offset}] = S[{sig.id}]")
        else:
            value = f"S[{sig.id}]" if len(sig.shape) == 1 else f"ravel(S[{sig.id}])"
            w.emit(f"row[{offset}:{offset + sig.size}] = {value}")
        offset += sig.size
    w.emit("return row")
    return w.compile("pack", bound=False)
