"""Solving a torn algebraic loop at every evaluation with scipy.optimize.root."""

from __future__ import annotations

import numpy as np
from scipy.optimize import root

from ..block import Unavailable
from ..errors import SimulationError


class LoopSolver:
    """Find the torn outputs z with z = G(z), G running the loop's tasks in order. The
    warm start (the last solution) is the run context's `loop_guesses[key]`."""

    def __init__(self, model, group, key=0):
        self.model, self.group, self.key = model, group, key
        self.outputs = [s for task in group.tasks for s in task.signals]
        inside = set(self.outputs)
        ext = []
        for task in group.tasks:
            for i in sorted(task.feedthrough):
                sid = task.block.inputs[i]
                if sid not in inside and sid not in ext:
                    ext.append(sid)
        self.external = ext
        self.torn_signals = [s for task in group.torn for s in task.signals]
        self.shapes = [model.signals[s].shape for s in self.torn_signals]
        self.sizes = [int(np.prod(sh, dtype=int)) for sh in self.shapes]
        self.first_guess = np.zeros(sum(self.sizes))
        self.untorn = [t for t in group.tasks if t not in group.torn]

    def _run(self, task, t, x, values, context):
        cb = task.block
        u = tuple(values[sid] if i in task.feedthrough else Unavailable(f"input of '{cb.path}'")
                  for i, sid in enumerate(cb.inputs))
        states = context.block_states(cb, x)
        if cb.block.caches:
            states += cb.block.cache_args(cb.block.cache_user(task.ports), t, u, *states)
        result = task.calc(t, u, *states)
        sids = task.signals
        if len(sids) == 1:
            values[sids[0]] = result
        else:
            values.update(zip(sids, result))

    def _residual(self, z, t, x, values, context):
        offset = 0
        for sid, shape, size in zip(self.torn_signals, self.shapes, self.sizes):
            chunk = z[offset:offset + size]
            values[sid] = float(chunk[0]) if shape == () else chunk.reshape(shape)
            offset += size
        for task in self.untorn:
            self._run(task, t, x, values, context)
        fresh = dict(values)
        for task in self.group.torn:
            self._run(task, t, x, fresh, context)
        new = np.concatenate([np.ravel(fresh[s]) for s in self.torn_signals])
        return z - new, fresh

    def __call__(self, t, x, ext, context):
        values = dict(zip(self.external, ext))
        guess = context.loop_guesses.get(self.key, self.first_guess)
        sol = root(lambda z: self._residual(z, t, x, values, context)[0], guess, method="hybr",
                   options={"xtol": 1e-13})
        residual, fresh = self._residual(sol.x, t, x, values, context)
        scale = 1.0 + np.max(np.abs(sol.x), initial=0.0)
        worst = np.max(np.abs(residual), initial=0.0)
        if not np.all(np.isfinite(residual)) or worst > 1e-8 * scale:
            names = ", ".join(f"'{b}'" for b in self.group.blocks)
            raise SimulationError(f"algebraic loop [{names}] did not converge at t = {t:.9g} s: "
                                  f"{sol.message}", time=float(t))
        context.loop_guesses[self.key] = sol.x
        return tuple(fresh[s] for s in self.outputs)
