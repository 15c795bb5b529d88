"""Steady-state initialisation (Simulink's trim): states that make the derivatives vanish.

`steady_state(model, hold=[...], moving=[...], bounds={...})` keeps the continuous
states of the `hold` blocks at their initial values and solves for all others so that
every derivative is zero, except those of the `moving` blocks (which may move from the
start). A loaded hydraulic arm starts at rest this way: hold the arm's joint angles,
solve for the chamber pressures, spool positions and controller states that hold it.
Where a model has several rest states (a closed valve traps any pressures that balance
the load), `bounds` keeps the search where the physics is: `{"j2/cylinder": [Pr, Ps]}`
bounds all of a block's states, `{"j2/cylinder[0]": [...]}` one of them. The initial
state is the starting guess.

A block whose equations alone leave its rest state undetermined may say which one is
physical: an optional method `rest_conditions(t, u, x, d)` returns extra residuals
(dimensionless, a sequence, empty when none are needed) that vanish there, e.g. a
leak-free valve at null, whose physical rest state is the limit of a vanishing leak.
They join the derivatives in the least-squares problem.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from ..errors import BlocksimError, SimulationError


def _indices(model, names, what):
    idx = []
    for name in names or ():
        cb = model.block(name)
        if not cb.x_size:
            raise BlocksimError(f"steady state: block '{name}' in '{what}' has no continuous state")
        idx.extend(range(cb.x_start, cb.x_start + cb.x_size))
    return np.array(sorted(set(idx)), dtype=int)


def _bounds(model, bounds, free):
    lo, hi = np.full(model.n_states, -np.inf), np.full(model.n_states, np.inf)
    names = model.state_names()
    for key, pair in (bounds or {}).items():
        try:
            low, high = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise BlocksimError(f"steady state: bounds of '{key}' must be [low, high], "
                                f"got {pair!r}") from None
        if key in names:
            idx = [names.index(key)]
        else:
            cb = model.block(key)
            idx = list(range(cb.x_start, cb.x_start + cb.x_size))
        lo[idx], hi[idx] = low, high
    return lo[free], hi[free]


def steady_state(model, hold=(), moving=(), bounds=None, t=0.0, x0=None, tol=1e-10,
                 context=None):
    """The continuous state (array) with zero derivatives, `hold` blocks kept at x0.

    bounds: {block path or state name: [low, high]} for the solved states. context: a
    fresh run context to evaluate the model in (default: a normal one; the accelerated
    mode passes its compiled one).
    Raises SimulationError, naming the worst states, if no such state is found within
    `tol` (relative to each derivative's size at x0, or its state's size per second).
    """
    x0 = model.x0.copy() if x0 is None else np.array(x0, dtype=float)
    held = _indices(model, hold, "hold")
    ignored = _indices(model, moving, "moving")
    free = np.setdiff1d(np.arange(model.n_states), held)
    rows = np.setdiff1d(np.arange(model.n_states), ignored)
    if not free.size:
        return x0
    ctx = model.new_context() if context is None else context   # this solve's own run state
    minor_checked, major_checked = ctx.checked()
    major_checked(t, x0, model.hits_at(t, init=True))   # fill held outputs
    f0 = minor_checked(t, x0)
    # a derivative counts as zero when small against its size at x0 and against its
    # state's own size per second (pressures of 1e7 Pa settle to a few mPa/s)
    scale = np.maximum(np.maximum(np.abs(f0[rows]), np.abs(x0[rows])), 1.0)
    conditions = _rest_conditions(ctx, t)

    def residual(z):
        x = x0.copy()
        x[free] = z
        r = ctx.minor(t, x)[rows] / scale
        return np.concatenate([r, conditions(x)]) if conditions else r

    lo, hi = _bounds(model, bounds, free)
    guess = x0[free]
    opts = dict(xtol=1e-15, ftol=1e-15, gtol=1e-15, x_scale="jac", max_nfev=200 * (free.size + 1))
    columns = None if conditions else getattr(ctx, "minor_columns", None)

    def jac(bounded):
        return "2-point" if columns is None else _columns_jacobian(
            lambda X: columns(t, X)[rows] / scale[:, None], x0, free,
            (lo, hi) if bounded else (-np.inf, np.inf))
    if np.isfinite(lo).any() or np.isfinite(hi).any():
        # a bounded search finds the basin of the physical rest state; an unbounded
        # Levenberg–Marquardt polish then converges where bounded methods stall
        span = np.where(np.isfinite(hi - lo), hi - lo, 1.0)
        guess = np.clip(guess, lo + 1e-6 * span, hi - 1e-6 * span)
        sol = least_squares(residual, guess, bounds=(lo, hi), method="dogbox", jac=jac(True),
                            **opts)
        polished = least_squares(residual, sol.x, method="lm", jac=jac(False), **opts)
        if np.all(polished.x >= lo) and np.all(polished.x <= hi) and polished.cost <= sol.cost:
            sol = polished
    else:
        sol = least_squares(residual, guess, method="lm", jac=jac(False), **opts)
    x = x0.copy()
    x[free] = sol.x
    r = ctx.minor(t, x)[rows]
    bad = np.abs(r) > tol * scale
    unmet = [] if not conditions else [
        f"{name} ({value:.3g})" for name, value in zip(conditions.names, conditions(x))
        if abs(value) > tol]
    if bad.any() or unmet:
        names = model.state_names()
        worst = [f"{names[rows[i]]} ({r[i]:.3g})" for i in np.argsort(-np.abs(r))[:4] if bad[i]]
        what = (f"derivatives of {', '.join(worst)} stay nonzero" if worst else
                f"the rest conditions of {', '.join(unmet)} are not met")
        raise SimulationError(f"no steady state found holding {list(hold)}: {what} "
                              f"({sol.message})", time=t, state=x)
    return x


def _columns_jacobian(residual_columns, x0, free, bounds):
    """jac(z) for least_squares: scipy's own '2-point' difference (approx_derivative's
    steps, one-sided within `bounds`), its columns evaluated in one call of
    `residual_columns` (the residuals at each column of a state matrix, n × k: a
    compiled context's minor_columns) instead of one call a column: the same Jacobian,
    bit for bit, in a quarter less of the flagship's rest-state solve. (least_squares
    treats a callable jac a little differently from its own difference: the rest
    state found may differ from that search's in its last bits.)"""
    from scipy.optimize._numdiff import _adjust_scheme_to_bounds, _compute_absolute_step
    lb, ub = (np.broadcast_to(b, free.shape) for b in bounds)

    def jac(z):
        z = np.asarray(z, dtype=float)
        h = _compute_absolute_step(None, z, z, "2-point")
        h, _ = _adjust_scheme_to_bounds(z, h, 1, "1-sided", lb, ub)
        X = np.repeat(x0[:, None], z.size + 1, axis=1)
        X[free] = z[:, None]
        for i, j in enumerate(free):
            X[j, i + 1] = z[i] + h[i]
        F = residual_columns(X)
        dx = (z + h) - z
        return (F[:, 1:] - F[:, :1]) / dx
    return jac


class _Conditions:
    """The blocks' `rest_conditions` as one residual function of the whole state."""

    def __init__(self, ctx, t, blocks):
        self.ctx, self.t, self.blocks = ctx, t, blocks
        self.nohits = [False] * (len(ctx.model.rates) + 1)
        self.names = [cb.path for cb, n in blocks for _ in range(n)]

    def __len__(self):
        return len(self.names)

    def __call__(self, x):
        ctx = self.ctx
        S = ctx.major(self.t, x, self.nohits)
        out = []
        for cb, _ in self.blocks:
            xb, db = ctx.block_states(cb, x)
            out.extend(cb.block.rest_conditions(self.t, ctx.model.block_inputs(cb, S), xb, db))
        return np.array(out, dtype=float)


def _rest_conditions(ctx, t):
    """The blocks that add rest conditions (and how many), evaluated at the initial
    state; None if there are none."""
    model = ctx.model
    S = ctx.major(t, model.x0, [False] * (len(model.rates) + 1))
    found = []
    for cb in model.blocks:
        hook = getattr(cb.block, "rest_conditions", None)
        if hook is None:
            continue
        xb, db = ctx.block_states(cb, model.x0)
        n = len(hook(t, model.block_inputs(cb, S), xb, db))
        if n:
            found.append((cb, n))
    return _Conditions(ctx, t, found) if found else None
