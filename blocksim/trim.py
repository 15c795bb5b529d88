"""Steady-state initialisation (Simulink's trim): states that make the derivatives vanish.

`steady_state(model, hold=[...], moving=[...])` keeps the continuous states of the
`hold` blocks at their initial values and solves for all others so that every
derivative is zero, except those of the `moving` blocks (which may move from the
start). A loaded hydraulic arm starts at rest this way: hold the arm's joint angles,
solve for the chamber pressures, spool positions and controller states that hold it.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from .errors import BlocksimError, SimulationError


def _indices(model, names, what):
    idx = []
    for name in names or ():
        cb = model.block(name)
        if not cb.x_size:
            raise BlocksimError(f"steady state: block '{name}' in '{what}' has no continuous state")
        idx.extend(range(cb.x_start, cb.x_start + cb.x_size))
    return np.array(sorted(set(idx)), dtype=int)


def steady_state(model, hold=(), moving=(), t=0.0, x0=None, tol=1e-10):
    """The continuous state (array) with zero derivatives, `hold` blocks kept at x0.

    Raises SimulationError, naming the worst states, if no such state is found within
    `tol` (relative to each derivative's scale at x0).
    """
    x0 = model.x0.copy() if x0 is None else np.array(x0, dtype=float)
    held = _indices(model, hold, "hold")
    ignored = _indices(model, moving, "moving")
    free = np.setdiff1d(np.arange(model.n_states), held)
    rows = np.setdiff1d(np.arange(model.n_states), ignored)
    if not free.size:
        return x0
    minor_checked, _ = model.checked()
    model.held_values[:] = [None] * len(model.signals)
    model.discrete[:] = model.d0
    model.checked()[1](t, x0, model.hits_at(t, init=True))   # fill held outputs
    f0 = minor_checked(t, x0)
    scale = np.maximum(np.abs(f0[rows]), 1.0)

    def residual(z):
        x = x0.copy()
        x[free] = z
        return model.minor(t, x)[rows] / scale

    sol = least_squares(residual, x0[free], method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        x_scale="jac", max_nfev=200 * (free.size + 1))
    x = x0.copy()
    x[free] = sol.x
    r = model.minor(t, x)[rows]
    bad = np.abs(r) > tol * scale
    if bad.any():
        names = model.state_names()
        worst = [f"{names[rows[i]]} ({r[i]:.3g})" for i in np.argsort(-np.abs(r))[:4] if bad[i]]
        raise SimulationError(f"no steady state found holding {list(hold)}: derivatives of "
                              f"{', '.join(worst)} stay nonzero ({sol.message})", time=t, state=x)
    return x
