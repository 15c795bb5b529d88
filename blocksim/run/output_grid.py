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
from ..options import MAX_OUTPUT_POINTS, check_setting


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


class GridRecording:
    """What the loop (run/simulate.py's `_Run`, a mixin of it) records: every major step,
    or on an output grid its times, filled from each step's dense output."""

    def _record(self, t, S, x, event=False, hits=None):
        """Record the major step at t: always without an output grid; with one, if t is
        its next time, or an event's side (`event`) on an output_step grid. Unrecorded
        rows are still checked."""
        grid = self.grid
        if grid is not None:
            i = self.grid_next
            if i < len(grid) and abs(grid[i] - t) <= 1e-12 * max(1.0, abs(t)):
                t, self.grid_next = grid[i], i + 1
            elif not (event and self.grid_events):
                if not math.isfinite(self.recorder.pack(S).sum()):
                    self._non_finite_output(t, x, hits)
                return
        row = self.recorder.record(t, S, x)
        if not math.isfinite(row.sum()):
            self._non_finite_output(t, x, hits)

    def _record_grid(self, t_end):
        """Record the output grid's times before t_end from the last step's dense output."""
        grid, i = self.grid, self.grid_next
        limit = t_end - 1e-12 * max(1.0, abs(t_end))
        if grid is None and self.refine > 1:   # refine − 1 rows evenly inside the step
            st = self.stepper
            h = (st.t - st.t_old) / self.refine
            times = [st.t_old + k * h for k in range(1, self.refine) if st.t_old + k * h < limit]
            if times:
                self._record_dense(times, st.dense())
            return
        if grid is None or i >= len(grid) or grid[i] >= limit:
            return
        j = i
        while j < len(grid) and grid[j] < limit:
            j += 1
        self._record_dense(grid[i:j], self.stepper.dense())   # one interpolant per step
        self.grid_next = j

    def _record_dense(self, times, dense):
        """Record the output grid's `times` (s, within the last step) from its interpolant."""
        for t in times:
            xi = np.array(dense(t), dtype=float)
            S = self.ctx.major(t, xi, self.nohits)
            if not math.isfinite(self.recorder.record(t, S, xi).sum()):
                self._non_finite_output(t, xi, None)
