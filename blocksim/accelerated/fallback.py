"""Callbacks without a kernel, called back from the compiled code (`numba.objmode`).

The compiled code calls `call(table, index, *args)`; `table` is a run's number in
TABLES, so cached code serves every run. Each entry restores what the normal mode
passes (an `Unavailable` for an input the output does not feed through from) and
returns the values as the compiled code declared them: floats and C-ordered float
arrays of the signal's shape. An entry that raises returns NaNs of those shapes and sets
its context's `fault` flag instead: an exception out of `numba.objmode` cannot be caught
in compiled code (a native segment's `try` would leave it pending), so the caller reads
the flag and evaluates the pass again in the normal mode, where it raises as it should.
"""

from __future__ import annotations

import itertools

import numpy as np

TABLES: dict[int, list] = {}
_ids = itertools.count(1)


def call(table, index, *args):
    return TABLES[table][index](*args)


def register(entries) -> int:
    """A new table for one run's entries; returns its number (release it after)."""
    key = next(_ids)
    TABLES[key] = entries
    return key


def release(key: int) -> None:
    TABLES.pop(key, None)


def as_declared(value, shape):
    """`value` as the compiled code expects a value of `shape`."""
    if shape == ():
        return float(value)
    return np.ascontiguousarray(value, dtype=float).reshape(shape)


class Entry:
    """A block callback as a fallback: the missing inputs restored, values converted."""

    def __init__(self, function, shapes, missing: dict | None = None):
        self.function, self.shapes = function, shapes   # shapes: one, or a list of them
        self.missing = missing or {}   # input index -> its Unavailable
        self.single = not isinstance(shapes, list)
        self.fault = np.zeros(1)   # the context's flag (AcceleratedContext sets it)

    def __call__(self, t, u, *rest):
        try:
            if self.missing:
                u = tuple(self.missing.get(i, v) for i, v in enumerate(u))
            value = self.function(t, u, *rest)
            if self.single:
                return as_declared(value, self.shapes)
            return tuple(as_declared(v, s) for v, s in zip(value, self.shapes))
        except Exception:
            self.fault[0] = 1.0
            if self.single:
                return as_declared(np.full(self.shapes, np.nan), self.shapes)
            return tuple(as_declared(np.full(s, np.nan), s) for s in self.shapes)


def type_name(shape) -> str:
    """numba's objmode type for a value of `shape`."""
    if shape == ():
        return "float64"
    return "float64[" + ", ".join([":"] * (len(shape) - 1) + ["::1"]) + "]"
