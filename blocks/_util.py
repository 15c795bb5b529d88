"""Small helpers shared by the block library."""

from __future__ import annotations

import numpy as np


def scalar_or_array(value):
    """A float for a 0-d array (fast Python arithmetic), else the array itself."""
    arr = np.asarray(value, dtype=float)
    return float(arr) if arr.ndim == 0 else arr


def broadcast_shape(*shapes):
    """numpy's broadcast of the given shapes, as a tuple."""
    return tuple(np.broadcast_shapes(*shapes))
