"""The output grid's rows within a variable step, compiled: the major pass at each grid
time's interpolated state and the logged signals packed into rows, in one call (the
normal loop makes one Python call of each per grid time: `_Run._record_dense`)."""

from __future__ import annotations

from .source import generate_pack


def generate_dense_rows(recorded) -> str:
    """dense_rows(T, X, hits, D, M, H, P, FB, R): R[n] ← the signals `recorded` at
    (T[n], X[n]), for each n; X (k × n_states) holds the interpolated states."""
    lines = ["def dense_rows(T, X, hits, D, M, H, P, FB, R):",
             "    hold = T.size < 0   # False, not as a literal: a literal would make numba",
             "    for n in range(T.size):   # compile `major` anew (fixed_step.py)",
             "        S = major(T[n], X[n], hits, hold, D, M, H, P, FB)[0]"]
    lines += ["        " + line for line in generate_pack(recorded, row="n")]
    lines += ["    return R"]
    return "\n".join(lines)
