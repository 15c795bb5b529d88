"""A diagram's step-end functions, which the native stepping loops (fixed_step.py,
variable_step.py) take as numba first-class functions.

The loops themselves are generic: one compiled loop for every diagram (per type of the
parameter tuple P and of the functions passed), its machine code cached once, since what
depends on the diagram is in these two small functions and its passes:

* `end_step(t, x, hits, decide, D, M, H, P, FB, row, want_g, g) -> dx/dt`: the major
  pass at (t, x) (deciding the modes if `decide`), the logged signals written into `row`,
  and if `want_g` the zero-crossing signals into `g`;
* `step_updates(t, x, hits, decide, D, M, H, P, FB) -> whether a work state changed`: the
  per-step updates of the blocks that update at every major step (updates.py) at the
  committed (t, x), their inputs from a major pass there with the modes held (the same
  signals as the step end's own: the modes did not change, or the step was not taken);
  a diagram without them passes `no_updates`, the same for every diagram;
* `grid_row(t, x, D, M, H, P, FB, row) -> the row's sum`: the logged signals at an
  output-grid time inside a step (the dense output's x, the modes held, the discrete
  signals as held), computed by their cone of the diagram alone: what the major pass
  gives them there, without the derivatives and the signals nothing logged reads
  (a quarter of a grid row's cost on the flagship). A diagram whose logged signals depend
  on a conditional subsystem (its held outputs are the major pass's to keep) gets the
  major pass and the packing instead.
"""

from __future__ import annotations

import functools
import inspect

from ..compiler.codegen import _cone, write_cone
from .source import AcceleratedWriter, crossing_inputs, generate_pack
from .updates import step_updaters

NAMES = ("end_step", "step_updates")
ROW = "grid_row"


def generate_step_end(model, recorded) -> str:
    """The source of `model`'s end_step, logging the signals `recorded`, and of its
    step_updates if it has per-step updates."""
    lines = ["def end_step(t, x, hits, decide, D, M, H, P, FB, row, want_g, g):",
             "    S, dx = major(t, x, hits, decide, D, M, H, P, FB)"]
    lines += ["    " + line for line in generate_pack(recorded, "row")]
    if model.n_zero_crossings:
        z = "(" + "".join(f"S[{sid}], " for sid in crossing_inputs(model)) + ")"
        lines += ["    if want_g:",
                  f"        g[:] = crossings(t, x, {z}, D, M, H, P, FB)"]
    lines.append("    return dx")
    if step_updaters(model):
        lines += ["", "", "def step_updates(t, x, hits, decide, D, M, H, P, FB):",
                  "    S, _ = major(t, x, hits, decide, D, M, H, P, FB)",
                  "    return updates(t, x, S, D, M, H, P, FB)"]
    return "\n".join(lines)


def generate_grid_row(program, recorded) -> str:
    """The source of grid_row (the module docstring) over `program`'s layout (its
    parameters, held values and kernels: the same as its passes')."""
    model = program.model
    header = "def grid_row(t, x, D, M, H, P, FB, row):"
    cone, needed = _cone(model, {s.id for s in recorded})
    if any(model.contexts.guard(item.block) is not None
           for item in cone if not hasattr(item, "torn")):
        lines = [header, f"    S, _ = major(t, x, np.zeros({len(model.rates) + 1}, "
                         f"dtype=np.bool_), False, D, M, H, P, FB)"]
        lines += ["    " + line for line in generate_pack(recorded, "row")]
        return "\n".join(lines + ["    return row.sum()"])
    w = AcceleratedWriter(program)
    w.emit(header, 0)
    write_cone(w, cone, needed)
    for line in generate_pack(recorded, "row", value="s{}"):
        w.emit(line)
    w.emit("return row.sum()")
    return "\n".join(w.lines)


def no_updates(t, x, hits, decide, D, M, H, P, FB):
    """step_updates of a diagram with no per-step updates (one for every diagram)."""
    return False


_types: dict = {}   # (the modules' functions, their argument types) -> function types


def function_types(program, hits_type):
    """The first-class function types of (minor, end_step, step_updates) for the pass
    arguments' types (D, M, H, P, FB), each compiled (or loaded) for them; kept per
    process (a study's members share the modules and the types)."""
    from numba import typeof, types
    run_module = program.run_module
    vector = types.float64[::1]
    tail = (vector, vector, vector, typeof(program.params), types.int64)
    key = (program.module.minor, run_module.end_step, run_module.step_updates, hits_type,
           tail)
    if key not in _types:
        signatures = {
            program.module.minor: (types.float64, vector, *tail),
            run_module.end_step: (types.float64, vector, hits_type, types.boolean, *tail,
                                  vector, types.boolean, vector),
            run_module.step_updates: (types.float64, vector, hits_type, types.boolean, *tail)}
        out = []
        for function, args in signatures.items():
            if args not in function.overloads:
                function.compile(args)
            out.append(types.FunctionType(function.overloads[args].signature))
        _types[key] = tuple(out)
    return _types[key]


def grid_row_type(program):
    """The first-class function type of `program`'s grid_row, compiled (or loaded)."""
    from numba import typeof, types
    vector = types.float64[::1]
    function = program.run_module.grid_row
    args = (types.float64, vector, vector, vector, vector, typeof(program.params),
            types.int64, vector)
    if args not in function.overloads:
        function.compile(args)
    return types.FunctionType(function.overloads[args].signature)


def step_end_module(program, recorded):
    """The generated module of `program`'s step-end functions logging `recorded` (with
    numba's C wrapper: the loops get them as first-class functions); a diagram without
    per-step updates gets `no_updates`, compiled once for every diagram."""
    from .program import _module
    passes = {n: getattr(program.module, n) for n in ("major", "crossings", "updates")
              if hasattr(program.module, n)}
    row = generate_grid_row(program.program, recorded)
    passes.update({name: f for f, name in program.program.kernels.items()})
    names = (NAMES if step_updaters(program.model) else NAMES[:1]) + (ROW,)
    module = _module([f"# passes {program.module.__name__}"],
                     [generate_step_end(program.model, recorded), row], names, passes,
                     wrapped=names)
    if "step_updates" not in names:
        module.step_updates = _no_updates_module().no_updates
    return module


def _no_updates_module():
    from .program import _module
    return _module(["# no per-step updates"], [_no_updates_source()], ["no_updates"], {},
                   wrapped=("no_updates",))


@functools.cache   # inspect.getsource reads the file: once
def _no_updates_source() -> str:
    return inspect.getsource(no_updates)
