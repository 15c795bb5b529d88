"""Joints resting on a stop and pushed into it are locked: the others' accelerations.

Helpers of ManipulatorDynamics' dynamics kernel (the generated module calls them,
codegen.py), plain numpy that numba also compiles (blocks/_jit.py).
"""

from __future__ import annotations

import numpy as np

from blocks._jit import jitable


@jitable
def locked_joints(q, qd, qdd, lo, hi):
    """Joints on a stop (positions q, lo, hi in rad or m) that q̈ and q̇ push into it."""
    return (((q >= hi) & (qdd > 0) & (qd >= 0))
            | ((q <= lo) & (qdd < 0) & (qd <= 0)))


@jitable
def free_accelerations(M, qdd, locked):
    """q̈ with the locked joints held (q̈ = 0 there) and the others solved from the same
    joint forces: M_ff·q̈_f = (M·q̈)_f, M the mass matrix, q̈ the unconstrained solution."""
    rhs = M @ qdd                        # = τ + Jᵀf − h, whatever qdd satisfied
    out = np.zeros_like(qdd)
    free = np.nonzero(~locked)[0]
    if free.size > 0:
        out[free] = np.linalg.solve(M[free][:, free], rhs[free])
    return out
