"""The native stepping loop of a fixed-step solver: the tableau's stages as compiled code.

`segment(...)` takes the fixed steps k..k_end (t_k = t0 + k·dt) from (t, x), writing the
rows the Python loop would record into preallocated arrays, exactly as that loop makes
them: the stages from the same tableau in the same order and the same operations
(`combine`), then the step end's major pass with the modes decided, whose dx/dt is the
next step's first stage. With an output grid, the grid times inside a step come first,
each from the step's cubic Hermite (the solver's dense output,
`solvers/base.py::Hermite`, its end slope one more minor pass) and a major pass there
with the modes held (`run/simulate.py::_record_grid`); the step end is a row only if it
is the next grid time (`_record`). It stops before committing a step at which anything
the Python loop must handle happens — a mode changes, a zero-crossing signal changes
sign, a state or logged value is not finite, the rows would not fit, a pass raises — and
returns how many steps it took; the Python loop then takes that step itself. Sample hits
and time events are never inside a segment (the caller ends it before them). After each
step the blocks that update at every major step do (updates.py); a changed work state
makes the next step's first stage and the crossings anew, as in the Python loop.

The loop is the same for every diagram and tableau (the tableau is its arguments AB,
C; the diagram its passes, first-class functions: step_end.py), so it is compiled once per
type of the diagram's parameter tuple and cached with its module (`segment_module`).
"""

from __future__ import annotations

import functools
import inspect

import numpy as np

# as the Python loop: a grid time within this (relative, at least absolute) of a step end
# is that step end
GRID_TOL = 1e-12


def combine(out, x, h, AB, r, K, s):
    """out = x + h·(a_j·K[j] + ...) with a = AB[r], over the stages j < s whose a_j ≠ 0,
    added left to right as numpy evaluates `x + h * (a0 * k0 + a1 * k1)` (the Python
    loop's stages, solvers/explicit_rk.py: the same bits), element by element (no
    temporary arrays, no row views); False, writing nothing, where every a_j is 0 (the
    argument is x itself)."""
    first = -1
    for j in range(s):
        if AB[r, j] != 0:
            first = j
            break
    if first < 0:
        return False
    for i in range(x.size):
        acc = AB[r, first] * K[first, i]
        for j in range(first + 1, s):
            if AB[r, j] != 0:
                acc = acc + AB[r, j] * K[j, i]
        out[i] = x[i] + h * acc
    return True


def modes_changed(M, Ms):
    """Whether a mode differs from its saved value (`not (M == Ms).all()`, no array made)."""
    for i in range(M.size):
        if M[i] != Ms[i]:
            return True
    return False


def crossed(g, g_new):
    """Whether a zero-crossing signal changed sign (or left or reached zero) in the step."""
    for i in range(g.size):
        if (g[i] < 0) != (g_new[i] < 0) or (g[i] > 0) != (g_new[i] > 0):
            return True
    return False


def segment(t, x, f0, g, t0, dt, k, k_end, hits, D, M, H, P, FB, FL, Ms, W, G, gi,
            gridded, has_updates, T, R, X, AB, C, minor, end_step, step_updates):
    """Steps k..k_end; returns how many it took. AB is the tableau's A with b as its last
    row, C its nodes; G the output grid (s, used if `gridded`), gi its next time's index;
    FL the context's fault flag (a fallback raised, fallback.py); Ms scratch for the
    modes. It writes where it stands into W after each
    step it takes (`progress` reads it), so that when a pass raises — numba's exceptions
    leave compiled code at once — the loop keeps the steps taken and their rows, restores
    the modes from Ms, and takes the failing step itself in the normal mode's passes
    where the compiled ones fail (context.py): it fails as the normal mode does. A
    fallback's failure ends the segment before its step, as a raise would. If the
    per-step updates after a step raise, W says so (pending 1: they wrote nothing, the
    loop runs them); if the passes after them do, pending 2 (the loop evaluates dx/dt
    and the crossings again)."""
    n = 0
    m = 0
    n_dense = 0
    nx, nz = x.size, g.size
    g = g.copy()   # the caller's stays as it was
    g_new = np.empty(nz)
    want_g = nz > 0
    # `decide` as a plain bool: a literal True or False would make numba compile
    # `major` anew for each instead of reusing the version the Python loop calls
    hold = k < 0
    decide = not hold
    row = np.empty(R.shape[1])
    xs = np.empty(nx)                 # a stage's argument
    stages = C.size
    K = np.empty((stages, nx))        # the stages' derivatives
    W[0], W[1], W[2], W[3], W[4], W[5] = n, m, gi, n_dense, t, 0
    W[6:6 + nx] = x
    W[6 + nx:6 + 2 * nx] = f0
    W[6 + 2 * nx:6 + 2 * nx + nz] = g
    while k <= k_end:
        Ms[:] = M
        t_new = t0 + k * dt
        h = t_new - t
        for i in range(nx):   # element by element: numba's row assignment broadcasts
            K[0, i] = f0[i]
        for s in range(1, stages):
            ts = t if C[s] == 0 else t + C[s] * h
            if combine(xs, x, h, AB, s, K, s):
                k_s = minor(ts, xs, D, M, H, P, FB)
            else:
                k_s = minor(ts, x, D, M, H, P, FB)
            for i in range(nx):
                K[s, i] = k_s[i]
        x_new = np.empty(nx)   # a new array a step: the rows and the passes' signals hold it
        if not combine(x_new, x, h, AB, stages, K, stages):
            x_new[:] = x
        if not np.isfinite(x_new.sum()):
            break
        f_new = end_step(t_new, x_new, hits, decide, D, M, H, P, FB, row, want_g, g_new)
        if modes_changed(M, Ms):
            M[:] = Ms
            break
        if crossed(g, g_new):
            break
        if not np.isfinite(row.sum()):
            break
        j = m
        gi0 = gi
        if gridded:
            near = GRID_TOL * max(1.0, abs(t_new))
            inside = gi < G.size and G[gi] < t_new - near
            f_end = f_new
            if inside:   # the dense output's end slope, as the stepper's
                f_end = minor(t_new, x_new, D, M, H, P, FB)
            while gi < G.size and G[gi] < t_new - near and j < T.size:
                q = (G[gi] - t) / h
                xi = ((1 + 2 * q) * (1 - q) ** 2 * x + q * (1 - q) ** 2 * h * f0
                      + q * q * (3 - 2 * q) * x_new + q * q * (q - 1) * h * f_end)
                end_step(G[gi], xi, hits, hold, D, M, H, P, FB, R[j], False, g_new)
                if not np.isfinite(R[j].sum()):
                    break
                T[j] = G[gi]
                X[j] = xi
                j += 1
                gi += 1
            if gi < G.size and G[gi] < t_new - near:
                gi = gi0   # a grid row failed or did not fit: not this step
                break
            at_grid = gi < G.size and abs(G[gi] - t_new) <= near
            if at_grid and j == T.size:
                gi = gi0
                break
            if inside:
                n_dense += 1
            if at_grid:
                T[j] = G[gi]
                R[j] = row
                X[j] = x_new
                j += 1
                gi += 1
        else:
            if j == T.size:
                break
            T[j] = t_new
            R[j] = row
            X[j] = x_new
            j += 1
        if FL[0] != 0.0:   # a fallback raised: the loop takes this step
            FL[0] = 0.0
            M[:] = Ms
            gi = gi0
            break
        m = j
        t, x, f0 = t_new, x_new, f_new
        g, g_new = g_new, g
        n += 1
        k += 1
        W[0], W[1], W[2], W[3], W[4], W[5] = n, m, gi, n_dense, t, 1 if has_updates else 0
        W[6:6 + nx] = x
        W[6 + nx:6 + 2 * nx] = f0
        W[6 + 2 * nx:6 + 2 * nx + nz] = g
        if has_updates:   # the Python loop's run_updates at the top of its next pass
            if step_updates(t, x, hits, hold, D, M, H, P, FB):
                W[5] = 2   # a changed work state changes dx/dt, and may move a crossing
                f0 = minor(t, x, D, M, H, P, FB)
                n_dense += 1
                if want_g:
                    end_step(t, x, hits, hold, D, M, H, P, FB, row, True, g)
                if FL[0] != 0.0:
                    FL[0] = 0.0
                    break
                W[3] = n_dense
                W[6 + nx:6 + 2 * nx] = f0
                W[6 + 2 * nx:6 + 2 * nx + nz] = g
            W[5] = 0
    return n


HELPERS = (combine, modes_changed, crossed)


def segment_module():
    """The generated module of `segment` (one for every diagram: the diagram's passes are
    its last arguments, first-class functions), its machine code cached once."""
    from .program import _module
    return _module(["# fixed-step segment"], [f"GRID_TOL = {GRID_TOL!r}", _source()],
                   [f.__name__ for f in (*HELPERS, segment)], {})


@functools.cache   # inspect.getsource reads the file: once
def _source() -> str:
    return "\n\n\n".join(inspect.getsource(f) for f in (*HELPERS, segment))


def progress(W, n_states, n_crossings):
    """What a segment wrote into W: (steps taken, rows written, next grid index, minor
    passes besides the stages', t, pending, x, dx/dt at t, crossings at t)."""
    a, b = 6 + n_states, 6 + 2 * n_states
    return (int(W[0]), int(W[1]), int(W[2]), int(W[3]), float(W[4]), int(W[5]),
            W[6:a].copy(), W[a:b].copy(), W[b:b + n_crossings].copy())


def progress_size(n_states, n_crossings) -> int:
    return 6 + 2 * n_states + n_crossings
