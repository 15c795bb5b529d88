"""The native stepping loop of a fixed-step solver: the tableau's stages as compiled code.

`segment(...)` takes the fixed steps k..k_end (t_k = t0 + k·dt) from (t, x), writing the
rows the Python loop would record into preallocated arrays, exactly as that loop makes
them: the stages from the same tableau in the same order, then the step end's major pass
with the modes decided, whose dx/dt is the next step's first stage. With an output grid
(a segment generated `gridded`: a run without one compiles none of the grid's code), the
grid times inside a step come first, each from the step's cubic Hermite (the solver's
dense output, `solvers/base.py::Hermite`, its end slope one more minor pass) and a
major pass there with the modes held (`run/simulate.py::_record_grid`);
the step end is a row only if it is the next grid time (`_record`). It stops before
committing a step at which anything the Python loop must handle happens — a mode
changes, a zero-crossing signal changes sign, a state or logged value is not finite, the
rows would not fit, a pass raises — and returns how many steps it took; the Python loop
then takes that step itself. Sample hits and time events are never inside a segment (the caller
ends it before them). After each step the blocks that update at every major step do
(updates.py); a changed work state makes the next step's first stage and the crossings
anew, as in the Python loop.
"""

from __future__ import annotations

from .source import crossing_inputs, generate_pack
from .updates import step_updaters

# as the Python loop: a grid time within this (relative, at least absolute) of a step end
# is that step end
GRID_TOL = 1e-12


def generate_segment(model, tableau, recorded, gridded) -> str:
    """The segment function for `tableau` (A, b, c, order) recording signals `recorded`,
    on an output grid if `gridded` (else the grid's code is left out: a third of the
    segment's compile time).

    segment(t, x, f0, g, t0, dt, k, k_end, hits, D, M, H, P, FB, FL, Ms, W, G, gi, T, R, X):
    G is the output grid (s), gi its next time's index; FL the context's fault
    flag (a fallback raised, fallback.py); Ms scratch for the modes. It writes where it
    stands into W after each step it takes (`progress` reads it), so that when a pass
    raises — numba's exceptions leave compiled code at once — the loop keeps the steps
    taken and their rows, restores the modes from Ms, and takes the failing step itself
    in the normal mode's passes where the compiled ones fail (context.py): it fails as
    the normal mode does. A fallback's failure ends the segment before its step, as a
    raise would. If the per-step updates after a step raise, W says so (pending 1: they
    wrote nothing, the loop runs them); if the passes after them do, pending 2 (the loop
    evaluates dx/dt and the crossings again)."""
    A, b, c, _ = tableau
    nz = model.n_zero_crossings
    lines = ["def segment(t, x, f0, g, t0, dt, k, k_end, hits, D, M, H, P, FB, FL, Ms, W, G, gi,",
             "            T, R, X):",
             "    n = 0",
             "    m = 0",
             "    n_dense = 0",
             *_progress(nz, 0),
             "    # `decide` as a plain bool: a literal True or False would make numba compile",
             "    # `major` anew for each (as long as `major` itself) instead of reusing the",
             "    # version the Python loop calls",
             "    hold = k < 0",
             "    decide = not hold",
             "    row = empty(R.shape[1])",
             "    xs = empty(x.size)   # a stage's argument",
             "    while k <= k_end:",
             "        Ms[:] = M",
             "        t_new = t0 + k * dt",
             "        h = t_new - t",
             "        k0 = f0"]
    for i, stage in enumerate(A[1:], start=1):
        ti = "t" if c[i] == 0 else f"t + {float(c[i])!r} * h"
        argument = "xs" if any(a != 0 for a in stage) else "x"
        lines += _stage(stage, "xs", "        ")
        lines.append(f"        k{i} = minor({ti}, {argument}, D, M, H, P, FB)")
    lines += ["        x_new = empty(x.size)",   # a new array a step: rows and S may hold it
              *_stage(b, "x_new", "        "),
              "        if not isfinite(x_new.sum()):",
              "            break",
              "        S, f_new = major(t_new, x_new, hits, decide, D, M, H, P, FB)",
              *_modes_changed("        "),
              "        S_end = S"]
    if nz:
        z = _read_crossings(model)
        lines += [f"        g_new = crossings(t_new, x_new, {z}, D, M, H, P, FB)",
                  "        if ((g < 0) != (g_new < 0)).any() or ((g > 0) != (g_new > 0)).any():",
                  "            break"]
    lines += ["        " + line for line in generate_pack(recorded, "row")]
    lines += ["        if not isfinite(row.sum()):",
              "            break",
              "        j = m",
              "        gi0 = gi",
              *(_grid_rows(recorded) if gridded else _step_row()),
              "        if FL[0] != 0.0:   # a fallback raised: the loop takes this step",
              "            FL[0] = 0.0",
              "            M[:] = Ms",
              "            gi = gi0",
              "            break",
              "        m = j",
              "        t, x, f0 = t_new, x_new, f_new",
              *(["        g = g_new"] if nz else []),
              "        n += 1",
              "        k += 1",
              *_progress(nz, 1 if step_updaters(model) else 0, "        "),
              *_updates(model),
              "    return n"]
    return "\n".join(lines)


def _stage(coefficients, target, indent) -> list[str]:
    """Lines writing x + h·Σ a_j·k_j into `target` element by element, without the
    temporary arrays numpy's expression makes, in its order of operations (the
    Python loop's stages, solvers/explicit_rk.py, give the same bits); nothing where
    every coefficient is 0 (the stage's argument is x itself)."""
    terms = [f"{float(a)!r} * k{j}[i]" for j, a in enumerate(coefficients) if a != 0]
    if not terms:
        return [f"{indent}{target}[:] = x"] if target == "x_new" else []
    return [f"{indent}for i in range(x.size):",
            f"{indent}    {target}[i] = x[i] + h * ({' + '.join(terms)})"]


def _modes_changed(indent) -> list[str]:
    """Lines ending the step where a mode changed (M against Ms, element by element:
    `(M == Ms).all()` would allocate), the modes put back."""
    return [f"{indent}changed = False",
            f"{indent}for i in range(M.size):",
            f"{indent}    if M[i] != Ms[i]:",
            f"{indent}        changed = True",
            f"{indent}if changed:",
            f"{indent}    M[:] = Ms",
            f"{indent}    break"]


def _step_row() -> list[str]:
    """Lines recording the step end's row (no output grid: every step is a row)."""
    return ["        if j == T.size:",
            "            break",
            "        T[j] = t_new",
            "        R[j] = row",
            "        X[j] = x_new",
            "        j += 1"]


def _grid_rows(recorded) -> list[str]:
    """Lines recording the output grid's rows within the step (its Hermite, a major pass
    with the modes held at each), and the step end's row if it is the next grid time."""
    return [f"        near = {GRID_TOL!r} * max(1.0, abs(t_new))",
            "        inside = gi < G.size and G[gi] < t_new - near",
            "        f_end = f_new",
            "        if inside:   # the dense output's end slope, as the stepper's",
            "            f_end = minor(t_new, x_new, D, M, H, P, FB)",
            "        while gi < G.size and G[gi] < t_new - near and j < T.size:",
            "            s = (G[gi] - t) / h",
            "            xi = ((1 + 2 * s) * (1 - s) ** 2 * x + s * (1 - s) ** 2 * h * f0",
            "                  + s * s * (3 - 2 * s) * x_new + s * s * (s - 1) * h * f_end)",
            "            S, _ = major(G[gi], xi, hits, hold, D, M, H, P, FB)",
            *["            " + line for line in generate_pack(recorded, "R", "j")],
            "            if not isfinite(R[j].sum()):",
            "                break",
            "            T[j] = G[gi]",
            "            X[j] = xi",
            "            j += 1",
            "            gi += 1",
            "        if gi < G.size and G[gi] < t_new - near:",
            "            gi = gi0   # a grid row failed or did not fit: not this step",
            "            break",
            "        at_grid = gi < G.size and abs(G[gi] - t_new) <= near",
            "        if at_grid and j == T.size:",
            "            gi = gi0",
            "            break",
            "        if inside:",
            "            n_dense += 1",
            "        if at_grid:",
            "            T[j] = G[gi]",
            "            R[j] = row",
            "            X[j] = x_new",
            "            j += 1",
            "            gi += 1"]


def progress(W, n_states, n_crossings):
    """What a segment wrote into W: (steps taken, rows written, next grid index, minor
    passes besides the stages', t, pending, x, dx/dt at t, crossings at t)."""
    a, b = 6 + n_states, 6 + 2 * n_states
    return (int(W[0]), int(W[1]), int(W[2]), int(W[3]), float(W[4]), int(W[5]),
            W[6:a].copy(), W[a:b].copy(), W[b:b + n_crossings].copy())


def progress_size(n_states, n_crossings) -> int:
    return 6 + 2 * n_states + n_crossings


def _progress(nz, pending, indent="    ") -> list[str]:
    """Lines writing where the segment stands into W (see `progress`)."""
    lines = ["W[0] = n", "W[1] = m", "W[2] = gi", "W[3] = n_dense", "W[4] = t",
             f"W[5] = {pending}", "W[6:6 + x.size] = x", "W[6 + x.size:6 + 2 * x.size] = f0"]
    if nz:
        lines.append("W[6 + 2 * x.size:6 + 2 * x.size + g.size] = g")
    return [indent + line for line in lines]


def _updates(model) -> list[str]:
    """The per-step updates after a taken step (the Python loop's `run_updates` at the
    top of its next pass): a changed work state changes dx/dt, and may move a crossing
    signal."""
    if not step_updaters(model):
        return []
    lines = ["        if updates(t, x, S_end, D, M, H, P, FB):",
             "            W[5] = 2",
             "            f0 = minor(t, x, D, M, H, P, FB)",
             "            n_dense += 1"]
    if model.n_zero_crossings:
        lines += ["            S, _ = major(t, x, hits, hold, D, M, H, P, FB)",
                  f"            g = crossings(t, x, {_read_crossings(model)}, D, M, H, P, FB)"]
    lines += ["            if FL[0] != 0.0:",
              "                FL[0] = 0.0",
              "                break",
              "            W[3] = n_dense",
              "            W[6 + x.size:6 + 2 * x.size] = f0"]
    if model.n_zero_crossings:
        lines.append("            W[6 + 2 * x.size:6 + 2 * x.size + g.size] = g")
    return lines + ["        W[5] = 0"]


def _read_crossings(model) -> str:
    """The tuple of signals S[...] the crossings pass reads (its Z argument)."""
    return "(" + "".join(f"S[{sid}], " for sid in crossing_inputs(model)) + ")"
