"""Helpers that kernels call (block contract point 11), at no cost in normal mode.

A kernel compiled by numba can call only functions numba knows. `@jitable` marks a
plain module-level helper (an orifice law, a chamber's pressure) as one: it stays the
same Python function, and is registered with numba (`register_jitable`) only once numba
compiles something, through numba's `numba_extensions` entry point (pyproject.toml), so
`import blocks` does not import numba. `@jitable(compiled=g)` gives numba another body `g`
for a helper whose Python version it cannot compile: `as_floats(a)` unpacks an array for
straight-line arithmetic, a list of Python floats in Python (CPython's float arithmetic is
several times faster than numpy scalars'), the array itself when compiled; an error helper
raises a message with numbers in Python, a constant one when compiled.
"""

from __future__ import annotations

import sys

_helpers: list = []
_registered = False


def jitable(function=None, *, compiled=None):
    """Mark `function` as callable from compiled kernels (compiled as it is, or as
    `compiled`, a function of the same arguments); returns it unchanged."""
    if function is None:
        return lambda f: jitable(f, compiled=compiled)
    _helpers.append((function, compiled))
    if _registered or "numba" in sys.modules:
        register_helpers()
    return function


def register_helpers() -> None:
    """Register every marked helper with numba (the entry point numba calls on its first
    compile; idempotent)."""
    global _registered
    from numba.extending import overload, register_jitable
    _registered = True
    while _helpers:
        function, compiled = _helpers.pop()
        if compiled is None:
            register_jitable(function)
        else:
            overload(function, strict=False)(lambda *args, _body=compiled: _body)


def _same_array(a):
    return a


@jitable(compiled=_same_array)
def as_floats(a) -> list:
    """The elements of a 1-d float array: Python floats here, the array when compiled."""
    return a.tolist()
