"""The point a diagram is linearised at, and a run context holding it (the Model is
never written to)."""

from __future__ import annotations

import numbers

import numpy as np

from ..errors import BlocksimError, LinearizationError
from ..compiler.model import SimState
from ..options import RunOptions


def operating_point(model, at) -> SimState:
    """at: None (the initial state, after the file's steady_state solve if it has one),
    "steady" (solve the steady state), a SimState, or a time t (s) of a run."""
    settings = RunOptions.from_mapping(model.diagram.simulation)
    steady = settings.steady_state
    t0 = settings.t_start or 0.0
    if isinstance(at, SimState):
        if np.size(at.x) != model.n_states or np.size(at.d) != model.n_discrete:
            raise LinearizationError(
                f"linearize: the SimState has {np.size(at.x)} continuous and {np.size(at.d)} "
                f"discrete states; model '{model.name}' has {model.n_states} and "
                f"{model.n_discrete} (a state of another model?)")
        return at.copy()
    if isinstance(at, numbers.Real) and not isinstance(at, bool):
        t = float(at)
        if not np.isfinite(t) or t < t0:
            raise LinearizationError(f"linearize: at = {at!r} must be a time at or after the "
                                     f"start ({t0:g} s)")
        if t > t0:
            from ..run.simulate import simulate
            # only the end state is wanted: the file's output grid may reach past t
            return simulate(model, t_final=t, output_times=[t]).final_state.copy()
        at = None
    if at is None or at == "steady":
        x = model.x0.copy()
        if steady is not None or at == "steady":
            from ..run.trim import steady_state
            steady = steady or {}
            x = steady_state(model, steady.get("hold", ()), steady.get("moving", ()),
                             steady.get("bounds"), t=t0)
        point = SimState(t0, x, model.d0.copy(), [])
        if model.contexts:   # conditional subsystems: on or off as a run starts them
            ctx = model.new_context(point)
            S = ctx.checked_major_modes()(t0, x, model.hits_at(t0, init=True))
            model.contexts.start_flags(ctx, t0, x, S)
            point.d = ctx.discrete.copy()
        return point
    raise LinearizationError(f"linearize: 'at' must be None, \"steady\", a SimState or a time "
                             f"in s, got {at!r}")


def evaluate_at(model, point: SimState):
    """(a Context holding the point, every signal's value there): held outputs from the
    point, else computed; the blocks' modes decided there (they are held while each
    block is differentiated)."""
    held = point.held
    if held and len(held) == len(model.signals) and all(
            held[i] is not None for i in model.held_signals):
        ctx = model.new_context(point)
        hits = [False] * (len(model.rates) + 1)
    else:
        ctx = model.new_context(SimState(point.t, point.x, point.d, [], point.modes))
        hits = model.hits_at(point.t, init=True)
    try:
        return ctx, ctx.checked_major_modes()(point.t, point.x, hits)
    except BlocksimError as exc:
        raise LinearizationError(f"linearize: the diagram cannot be evaluated at the operating "
                                 f"point (t = {point.t:g} s): {exc}") from exc
