"""Triangular solves of small LU factors without BLAS, so results don't depend on its threads.

OpenBLAS solves a complex system with one right-hand side (`zgetrs`, as scipy's Radau
does at every Newton iteration) by a different path for one thread than for several,
so `OPENBLAS_NUM_THREADS` changed the flagship's steps in the last bits, and from there
its whole trajectory. These substitutions use numpy's element-wise operations only, in a
fixed order; the factorisation stays LAPACK's, which is thread-independent for the
small dense matrices this is used for (see docs/architecture.md, "Determinism").
"""

from __future__ import annotations

import numpy as np
PLAIN_SOLVE_MAX_STATES = 80   # above: LAPACK's solve (its factorisation threads anyway)


def solve_lu_plain(factors, b):
    """x with A x = b, from scipy.linalg.lu_factor's (lu, piv): the same column-oriented
    forward and back substitution as LAPACK's getrs, in numpy element-wise operations."""
    lu, piv = factors
    x = np.array(b, dtype=np.result_type(lu, b))
    for i, p in enumerate(piv):   # the row interchanges, in LAPACK's order
        if p != i:
            x[i], x[p] = x[p], x[i]
    n = len(x)
    for j in range(n - 1):        # L has a unit diagonal
        x[j + 1:] -= lu[j + 1:, j] * x[j]
    for j in range(n - 1, -1, -1):
        x[j] /= lu[j, j]
        x[:j] -= lu[:j, j] * x[j]
    return x


def use_plain_solves(solver, solve=None):
    """Make a dense scipy Radau or BDF solver's linear solves thread-independent, with
    `solve` (factors, b) -> x (default solve_lu_plain)."""
    if solver.n <= PLAIN_SOLVE_MAX_STATES and not hasattr(solver.J, "tocsc"):
        solver.solve_lu = solve or solve_lu_plain
    return solver

