"""A Model's accelerated program: the generated module, cached on disk, compiled by numba.

The module's source holds only the diagram's structure (which kernel each call site
uses, the state and signal layout, the solver's tableau, the logged signals) and the
kernels' fingerprints, never a parameter value: members of a study that differ in
values share one module and its compiled code. It is written to the code cache's safe
folder (`blocksim/compiler/code_cache.py`: owner, mode and sha256 are checked before it
is read), as `accelerated/m_<sha256>.py`, and its functions' machine code, keyed by that
sha256, in `accelerated/numba/` (disk_cache.py, checked the same way): a second process
loads it instead of compiling.
"""

from __future__ import annotations

import hashlib
import os
import sys
import types
import weakref
from pathlib import Path

from ..compiler import code_cache
from . import disk_cache, shape_errors, step_end
from .dense_rows import generate_dense_rows
from .kernels import fingerprint, jitted
from .source import (Program, generate_crossings, generate_major, generate_minor,
                     generate_minor_columns, module_header)
from .updates import compilable, generate_updates, step_updaters

_loaded: dict = {}   # sha256 of a module's source -> the module (one per process)
PREFIX = "blocksim_accelerated_"   # the generated modules' names
LLVM_OPT = 1   # LLVM's optimisation level while numba compiles them (numba's default: 3)


_PROGRAMS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()   # model -> {choices: program}

class AcceleratedProgram:
    """The compiled passes of one model (and, for a run taking native steps, its step
    ends, or for a variable-step run of scipy's on an output grid, its dense rows: a
    module of its own, so runs with any solver share the passes' compiled code)."""

    def __init__(self, model, recorded=(), dense_rows=False, native_steps=False):
        self.model = model
        program = Program(model)
        parts = [generate_minor(program), generate_major(program)]
        names = ["minor", "major"]
        if model.n_states:
            parts.append(generate_minor_columns())
            names.append("minor_columns")
        if model.n_zero_crossings:
            parts.append(generate_crossings(program))
            names.append("crossings")
        if model.n_states and step_updaters(model) and compilable(model):
            parts.append(generate_updates(program))
            names.append("updates")
        self.program = program
        self.params = program.param_tuple()
        self.fallbacks = program.fallbacks
        stamp = [f"# {name} = {f.__module__}.{f.__qualname__} {fingerprint(f)}"
                 for f, name in program.kernels.items()]
        kernels = {name: f for f, name in program.kernels.items()}
        # minor with numba's C wrapper: the native variable-step solvers take it as a
        # first-class function (variable_step.py), which needs the wrapper's address
        self.module = _module(stamp, parts, names, kernels, wrapped=("minor",))
        # the run's own functions, over the logged signals: the step ends a native
        # segment calls (step_end.py; the segment itself is one for every diagram:
        # fixed_step.py, variable_step.py), or a variable-step solver's rows at
        # output-grid times
        self.run_module = None
        if model.n_states and native_steps:
            self.run_module = step_end.step_end_module(self, recorded)
            parts.append(step_end.generate_step_end(model, recorded))
        elif model.n_states and dense_rows:
            source = generate_dense_rows(recorded)
            self.run_module = _module([f"# passes {self.module.__name__}"], [source],
                                      ["dense_rows"], {n: getattr(self.module, n) for n in names})
            parts.append(source)
        self.lines = sum(part.count("\n") + 1 for part in parts)   # compile_record's size
        where = disk_cache.folder()
        self.folder = None if where is None else where.parent    # the compile records'

    @classmethod
    def of(cls, model, recorded=(), dense_rows=False, native_steps=False):
        """The program for these choices, made once per model and cache folder: its
        source holds no parameter value, and a model's kernels and their parameters are
        fixed when it is compiled, so a model's later runs reuse it (generating the
        source is ~25 ms of the flagship's run)."""
        where = disk_cache.folder()
        key = (tuple(s.id for s in recorded), bool(dense_rows), bool(native_steps),
               None if where is None else str(where))
        made = _PROGRAMS.setdefault(model, {})   # beside the model: a run leaves it as it was
        if key not in made:
            made[key] = cls(model, recorded, dense_rows, native_steps)
        return made[key]

    def function(self, name):
        if name in ("dense_rows", *step_end.NAMES):
            return getattr(self.run_module, name)
        return getattr(self.module, name)


def _module(stamp, parts, names, functions, wrapped=()):
    """The module of these generated functions (`functions`: the globals it calls), its
    compiled functions' machine code cached in the checked folder (disk_cache.py); those
    named in `wrapped` keep numba's C wrapper."""
    body = "\n".join(["# blocksim accelerated model (generated: engine identifiers only)"]
                     + stamp + module_header() + ["", ""] + ["\n\n\n".join(parts)] + [""]
                     + [f"{n} = njit(no_cfunc_wrapper={n not in wrapped})({n})"
                        for n in names]) + "\n"
    sha = hashlib.sha256(body.encode()).hexdigest()
    if sha in _loaded:
        return _loaded[sha]
    where = disk_cache.folder()
    path = None if where is None else where.parent / f"m_{sha[:40]}.py"
    if path is not None:
        _write_module(path, body)
    _install_optimise_less()
    shape_errors.install()   # numba's slice-shape message: 3 s of a first compile, now ~0
    module = types.ModuleType(f"{PREFIX}{sha[:16]}")
    module.__dict__.update({name: f if hasattr(f, "py_func") else jitted(f, python=False)
                            for name, f in functions.items()})
    filename = str(path) if path is not None else f"<blocksim accelerated {sha[:16]}>"
    module.__file__ = filename
    # numba's object-mode code (a fallback) finds its globals by the module's name
    sys.modules[module.__name__] = module
    # the text in memory, not the file: the cache's key is its sha256
    exec(compile(body, filename, "exec", dont_inherit=True), module.__dict__)  # noqa: S102 - own code
    if path is not None:
        for name in names:
            disk_cache.attach(getattr(module, name), path.stem, sha, where)
    _loaded[sha] = module
    return module


def _write_module(path: Path, body: str) -> None:
    """The module's text in the code cache (for numba's messages and the reader), written
    anew if missing, altered or not ours (one warning then)."""
    try:
        if code_cache.read_stamped(path) == body.encode():
            return
    except (code_cache.UnsafeCache, code_cache.DamagedEntry) as exc:
        disk_cache.warn_once(path, f"blocksim: the accelerated mode's cache file {path} "
                                   f"could not be used ({exc}): written anew")
    code_cache.write_atomic(path, body)


_optimise_less = []   # the listener, once installed


def _install_optimise_less() -> None:
    """While numba compiles a generated module's function (and the kernels it compiles
    on the way), LLVM optimises at level LLVM_OPT instead of numba's 3, unless the user
    chose one (NUMBA_OPT): each pass re-optimises every kernel linked into it, and at
    level 1 the flagship compiles in an eighth less CPU time, runs as fast and gives
    the same bits (IEEE arithmetic at any level, no fast-math). numba reads
    `config.OPT` for each pass manager it builds and lets users set it at run time; it
    is restored when that compile ends (numba compiles under one lock)."""
    if _optimise_less:
        return
    from numba.core import config, event

    class OptimiseLess(event.Listener):
        def __init__(self):
            self.depth, self.saved = 0, None

        def ours(self, ev):
            function = getattr(ev.data.get("dispatcher"), "py_func", None)
            return (getattr(function, "__module__", None) or "").startswith(PREFIX)

        def on_start(self, ev):
            if self.ours(ev):
                if self.depth == 0:
                    self.saved = config.OPT
                    if "NUMBA_OPT" not in os.environ:
                        config.OPT = config._OptLevel(LLVM_OPT)
                self.depth += 1

        def on_end(self, ev):
            if self.ours(ev):
                self.depth -= 1
                if self.depth == 0:
                    config.OPT = self.saved

    _optimise_less.append(OptimiseLess())
    event.register("numba:compile", _optimise_less[0])
