"""The implicit methods' LU solves, compiled: `solvers/plain_lu.py`'s substitutions as
loops numba compiles, in the same order and without BLAS (so thread-independent, as
there). Real systems give the same bits as the normal mode's; complex ones differ in the
last bits, as numpy's complex multiply is vectorised with fused multiply-adds.

scipy's Radau solves two systems at each Newton iteration: in numpy operations each
costs ~100 µs for the flagship's 24 states, here ~1 µs.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from . import disk_cache


@njit
def _substitute(lu, piv, x):
    """x ← A⁻¹ x in place, A = P·L·U from lu_factor's (lu, piv): LAPACK getrs's order."""
    n = x.shape[0]
    for i in range(n):   # the row interchanges
        p = piv[i]
        if p != i:
            x[i], x[p] = x[p], x[i]
    for j in range(n - 1):   # L has a unit diagonal
        xj = x[j]
        for i in range(j + 1, n):
            x[i] -= lu[i, j] * xj
    for j in range(n - 1, -1, -1):
        x[j] /= lu[j, j]
        xj = x[j]
        for i in range(j):
            x[i] -= lu[i, j] * xj
    return x


_cached: list = []   # whether _substitute's cache was chosen (at its first use)


def solve_lu_compiled(factors, b):
    """x with A x = b, from scipy.linalg.lu_factor's (lu, piv)."""
    if not _cached:   # in blocksim's checked folder, never beside the package
        disk_cache.attach_package_function(_substitute)
        _cached.append(True)
    lu, piv = factors
    return _substitute(lu, piv, np.array(b, dtype=np.result_type(lu, b)))
