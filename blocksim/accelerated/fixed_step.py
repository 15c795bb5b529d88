"""The native stepping loop of a fixed-step solver: the tableau's stages as compiled code.

`segment(...)` takes the fixed steps k..k_end (t_k = t0 + k·dt) from (t, x), recording
each step's logged signals into preallocated rows, exactly as the Python loop does them:
the stages from the same tableau in the same order, then the step end's major pass with
the modes decided, whose dx/dt is the next step's first stage. It stops before
committing a step at which anything the Python loop must handle happens — a mode
changes, a zero-crossing signal changes sign, a state or logged value is not finite —
and returns how many steps it took; the Python loop then takes that step itself.
Sample hits and time events are never inside a segment (the caller ends it before them).
"""

from __future__ import annotations

from ..solvers.explicit_rk import _stage_expr
from .source import crossing_inputs, generate_pack


def generate_segment(model, tableau, recorded) -> str:
    """The segment function for `tableau` (A, b, c, order) recording signals `recorded`."""
    A, b, c, _ = tableau
    lines = ["def segment(t, x, f0, g, t0, dt, k, k_end, hits, D, M, H, P, FB, T, R, X):",
             "    n = 0",
             "    Ms = M.copy()",
             "    while k <= k_end:",
             "        t_new = t0 + k * dt",
             "        h = t_new - t",
             "        k0 = f0"]
    for i, row in enumerate(A[1:], start=1):
        ti = "t" if c[i] == 0 else f"t + {float(c[i])!r} * h"
        lines.append(f"        k{i} = minor({ti}, {_stage_expr(row)}, D, M, H, P, FB)")
    lines += [f"        x_new = {_stage_expr(b)}",
              "        if not isfinite(x_new.sum()):",
              "            break",
              "        Ms[:] = M",
              "        S, f_new = major(t_new, x_new, hits, True, D, M, H, P, FB)",
              "        if not (M == Ms).all():",
              "            M[:] = Ms",
              "            break"]
    if model.n_zero_crossings:
        z = "".join(f"S[{sid}], " for sid in crossing_inputs(model))
        lines += [f"        g_new = crossings(t_new, x_new, ({z}), D, M, H, P, FB)",
                  "        if ((g < 0) != (g_new < 0)).any() or ((g > 0) != (g_new > 0)).any():",
                  "            break"]
    lines += ["        " + line for line in generate_pack(recorded)]
    lines += ["        if not isfinite(R[n].sum()):",
              "            break",
              "        T[n] = t_new",
              "        X[n] = x_new",
              "        t, x, f0 = t_new, x_new, f_new",
              *(["        g = g_new"] if model.n_zero_crossings else []),
              "        n += 1",
              "        k += 1",
              "    return n, t, x, f0, g"]
    return "\n".join(lines)
