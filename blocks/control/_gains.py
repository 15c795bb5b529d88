"""Gains that are a scalar or a 3×3 matrix acting on 3-vectors (forces, velocities)."""
from __future__ import annotations

import numpy as np

from blocks._jit import jitable


def vector_gain(block, name):
    """Parameter `name` of `block` as a float (scalar gain) or a (3, 3) array.

    A matrix must be passive: its symmetric part positive semi-definite, the
    matrix counterpart of a scalar >= 0. Fails with a ParameterError otherwise."""
    value = getattr(block, name)
    if value.ndim == 0:
        if value < 0:
            block.fail(name, f"must be >= 0, got {float(value)}")
        return float(value)
    if value.shape != (3, 3):
        block.fail(name, f"must be a scalar or a 3x3 matrix, got shape {value.shape}")
    sym = 0.5 * (value + value.T)
    lowest = float(np.linalg.eigvalsh(sym).min())
    if lowest < -1e-12 * max(1.0, float(np.abs(value).max())):
        block.fail(name, f"must have a positive semi-definite symmetric part (a passive "
                         f"gain), got smallest eigenvalue {lowest:g}")
    return np.array(value)


def kernel_gain(gain) -> tuple:
    """A gain from `vector_gain` as kernel parameters (is_matrix, scalar, matrix): the
    kernels' `apply_gain` picks one without a type test (block contract point 11)."""
    if type(gain) is float:
        return False, gain, np.zeros((3, 3))
    return True, 0.0, gain


@jitable
def apply_gain(is_matrix, scalar, matrix, v):
    """scalar·v, or matrix @ v when is_matrix."""
    return matrix @ v if is_matrix else scalar * v
