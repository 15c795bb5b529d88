"""The output grid: the times a run records at when `output_step` or `output_times` is set.

`output_step` h gives t0, t0 + h, t0 + 2h, ... (each n·h from an integer n, never
accumulated) up to t_final, and t_final itself. `output_times` gives the times
directly. Between solver steps the recorded values come from the solver's dense output
(scipy's interpolants, the cubic Hermite of a fixed-step method); zero-crossing events
are recorded as well, their two sides at the same t.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import BlocksimError
from .options import MAX_OUTPUT_POINTS, check_setting


def make_grid(t0: float, tf: float, output_step=None, output_times=None):
    """The recording times (s) as an increasing array, or None to record every step."""
    if output_step is not None and output_times is not None:
        raise BlocksimError("give output_step or output_times, not both")
    if output_step is not None:
        h = check_setting("output_step", output_step)
        n = math.floor((tf - t0) / h * (1 + 1e-12) + 1e-9)
        if n + 2 > MAX_OUTPUT_POINTS:
            raise BlocksimError(f"output_step {h:g} s gives {n + 1} output times from "
                                f"{t0:g} to {tf:g} s; at most {MAX_OUTPUT_POINTS} are allowed")
        grid = t0 + np.arange(n + 1) * h
        if tf - grid[-1] > 1e-9 * h:
            grid = np.append(grid, tf)
        grid[-1] = min(grid[-1], tf)
        return grid
    if output_times is None:
        return None
    try:
        times = np.asarray(output_times, dtype=float).ravel()
    except (TypeError, ValueError):
        raise BlocksimError(f"output_times must be a list of times (s), got {output_times!r}") \
            from None
    if times.size > MAX_OUTPUT_POINTS:
        raise BlocksimError(f"output_times has {times.size} times; at most "
                            f"{MAX_OUTPUT_POINTS} are allowed")
    if (times.size == 0 or not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0)
            or times[0] < t0 or times[-1] > tf):
        raise BlocksimError(f"output_times must be increasing and within [{t0:g}, {tf:g}] s")
    return times
