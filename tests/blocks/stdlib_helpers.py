"""Helpers shared by the standard block library's tests."""

import numpy as np

from blocksim import Diagram, simulate


def run(parts: dict, wires, t_final, algebraic_loops="error", **options):
    """Simulate the blocks `parts` ({name: block}) wired by (source, destination) pairs."""
    d = Diagram("test")
    for name, block in parts.items():
        d.add(name, block)
    for src, *dsts in wires:
        d.connect(src, *dsts)
    return simulate(d.compile(algebraic_loops=algebraic_loops), t_final=t_final, **options)


def away_from(t, instants, margin=1e-9):
    """Mask of the times farther than `margin` from every instant (where a signal jumps,
    a result holds two rows, before and after)."""
    t = np.asarray(t)
    mask = np.ones(t.shape, dtype=bool)
    for s in np.atleast_1d(instants):
        mask &= np.abs(t - s) > margin
    return mask


def event_times(result):
    return np.array(result.stats.get("event_times", []), dtype=float)


def at(result, name, times):
    """Signal `name` at each of `times`: the last row recorded at exactly that time
    (after the events and sample hits there)."""
    values = result[name]
    rows = []
    for tk in np.atleast_1d(times):
        idx = np.flatnonzero(result.t == tk)
        if idx.size == 0:
            raise AssertionError(f"no row at t = {tk!r}")
        rows.append(values[idx[-1]])
    return np.array(rows)


def mode_times(result, before=1e-9):
    """The instant whose mode each row shows: its own time, or for the left row of an
    event instant (the first of two rows at one t) a time just before it — the left
    side keeps the mode held through the step that reached the event."""
    return np.where(result.left_rows, result.t - before, result.t)
