"""Helpers that kernels call (block contract point 11), at no cost in normal mode.

A kernel compiled by numba can call only functions numba knows. `@jitable` marks a
plain module-level helper (an orifice law, a chamber's pressure) as one: it stays the
same Python function, and is registered with numba (`register_jitable`) only once numba
compiles something, through numba's `numba_extensions` entry point (pyproject.toml), so
`import blocks` does not import numba. `as_floats(a)` unpacks an array for straight-line
arithmetic: a list of Python floats in Python (CPython's float arithmetic is several times
faster than numpy scalars'), the array itself when compiled.
"""

from __future__ import annotations

import sys

_helpers: list = []
_registered = False


def jitable(function):
    """Mark `function` as callable from compiled kernels; returns it unchanged."""
    _helpers.append(function)
    if _registered or "numba" in sys.modules:
        register_helpers()
    return function


def as_floats(a) -> list:
    """The elements of a 1-d float array: Python floats here, the array when compiled."""
    return a.tolist()


def register_helpers() -> None:
    """Register every marked helper with numba (the entry point numba calls on its first
    compile; idempotent)."""
    global _registered
    from numba.extending import overload, register_jitable
    if not _registered:
        overload(as_floats)(lambda a: lambda a: a)
        _registered = True
    while _helpers:
        register_jitable(_helpers.pop())
