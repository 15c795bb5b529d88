"""The work-state updates of the blocks that update at every major step (a continuous
rate: RateLimiter, Memory, Backlash, HitCrossing, ...), compiled, so a fixed-step
solver's native segment takes them after each step as the Python loop does
(`compiler/context.py::run_updates`). Discrete-rate updates happen at sample hits, which
end a segment: they stay in Python.
"""

from __future__ import annotations

from .kernels import kernel_of
from .source import AcceleratedWriter


def step_updaters(model) -> list:
    """The blocks whose update runs at every major step."""
    return [cb for cb in model.update_blocks if not cb.rate.is_discrete]


def compilable(model) -> bool:
    """Whether every per-step update has a kernel (else the loop must run them)."""
    return all(kernel_of(cb.block.update) is not None for cb in step_updaters(model))


def generate_updates(program) -> str:
    """updates(t, x, S, D, M, H, P, FB) -> whether a work state changed: each per-step
    update's new work state written into D, in the model's order, once all are computed
    (one that raises leaves D as it was: the loop then runs them all, fixed_step.py)."""
    model = program.model
    w = AcceleratedWriter(program)
    w.emit("def updates(t, x, S, D, M, H, P, FB):", 0)
    w.emit("changed = False")
    blocks = step_updaters(model)
    for sid in dict.fromkeys(sid for cb in blocks for sid in cb.inputs):
        w.emit(f"s{sid} = S[{sid}]")
    done = set()
    for cb in blocks:
        w.state_reads(cb, done, True, 1)
        # inside a conditional subsystem: only while it runs (Context.run_updates's rule),
        # judged once, before any work state is written
        active = model.contexts.active(cb)
        i = 1 if active is None else 2
        if active is not None:
            w.emit(f"active{cb.index} = {active}")
            w.emit(f"if active{cb.index}:")
        fn, tail = w.callee("u", cb.block.update)
        w.call(f"new{cb.index}", fn, w.args(cb, None) + tail, f"block {cb.label} update",
               (), i)
    for cb in blocks:
        if not cb.d_size:
            continue
        i = 1
        if model.contexts.active(cb) is not None:
            w.emit(f"if active{cb.index}:")
            i = 2
        a, b = cb.d_start, cb.d_start + cb.d_size
        w.emit(f"new{cb.index} = asarray(new{cb.index}, dtype=float64).ravel()", i)
        w.emit(f"if not (D[{a}:{b}] == new{cb.index}).all():", i)
        w.emit(f"D[{a}:{b}] = new{cb.index}", i + 1)
        w.emit("changed = True", i + 1)
    w.emit("return changed")
    return "\n".join(w.lines)
