"""The implicit solvers' Jacobian d(dx/dt)/dx of a run, joined from the blocks' own.

Used where a block asks for it (`Block.solver_jacobian`: an FMU's directional
derivatives, exact, where each finite-difference column of the whole model would call
the FMU again). At (t, x) the signals come from the run's Context with the modes and
discrete states held, as in a solver step; each continuous block is differentiated as
`linearize` does (its own `jacobian`, else complex step or central differences, one
block at a time) and the wiring joins them. Discrete blocks, sources and pure delays
are held: within a step they do not move with x.
"""

from __future__ import annotations

import numpy as np

from ..errors import LinearizationError, SimulationError
from .interconnect import Points, Wiring, continuous
from .linearize import Plan, join


def build(model, ctx):
    """jac(t, x) -> d(dx/dt)/dx (n × n) for the run of `model` in `ctx`."""
    plans = [Plan(cb, "x" if cb.x_size else None, range(cb.x_start, cb.x_start + cb.x_size))
             for cb in model.blocks
             if not cb.rate.is_discrete and cb.block.linear_delay() is None]
    no_hits = [False] * (len(model.rates) + 1)
    n = model.n_states

    def jac(t, x):
        S = ctx.major(t, x, no_hits)
        wiring = Wiring(model, n, 0)
        try:
            join(model, ctx, t, x, S, plans, wiring, {})
        except LinearizationError as exc:   # its words are linearize's; this is a run
            raise SimulationError(f"the implicit solver's Jacobian at t = {t:g} s: "
                                  f"{str(exc).removeprefix('linearize: ')}") from None
        n_s = wiring.n_s
        nowhere = Points(np.zeros((n_s, 0)), np.ones(n_s), np.zeros((0, n_s)),
                         np.zeros((0, n_s)))
        return continuous(wiring, nowhere)[0]
    return jac
