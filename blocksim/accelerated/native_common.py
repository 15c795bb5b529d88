"""What the native variable-step solvers share: the slots of their scalar state W, scipy's
RMS norm.

W (float64) is held by the Python stepper (variable_step.py) and read and written by
the compiled code, so a step the Python loop takes and the native segment's steps
continue one another. Slots past the common ones are each method's own.
"""

from __future__ import annotations

import numpy as np
from numba import njit

TNOW, TOLD, HABS, TB, MAXS, RTOL, FIRST, INIT, NRHS, NREJ, HPREV, DENSE, ORDER = range(13)
SLOTS = 32   # the size of W


@njit   # compiled into the generated modules that call it (cached with them)
def rms(x):
    """scipy's `norm` (integrate/_ivp/common.py): ‖x‖₂ / √n."""
    acc = 0.0
    for v in x.ravel():
        acc += v * v
    return np.sqrt(acc) / x.size ** 0.5

