"""Helpers that kernels call (block contract point 11), at no cost in normal mode.

The accelerated mode compiles a kernel with the plain module-level functions it calls
(blocksim/accelerated/kernels.py finds them in its globals), so a helper needs no
registration. `@jitable` marks one as meant for compiled kernels; `@jitable(compiled=g)`
gives the compiled code another body `g` (a function of the same arguments) for a helper
whose Python version numba cannot compile, or should not: `as_floats(a)` unpacks an
array for straight-line arithmetic, a list of Python floats in Python (CPython's float
arithmetic is several times faster than numpy scalars'), the array itself when compiled;
an error helper raises a message with numbers in Python, a constant one when compiled.
Both only set the attribute the engine reads (`blocksim.block.COMPILED_BODY`): neither
imports numba.
"""

from __future__ import annotations

from blocksim.block import COMPILED_BODY


def jitable(function=None, *, compiled=None):
    """Mark `function` as callable from compiled kernels (compiled as it is, or as
    `compiled`); returns it unchanged."""
    if function is None:
        return lambda f: jitable(f, compiled=compiled)
    setattr(function, COMPILED_BODY, function if compiled is None else compiled)
    return function


def register_helpers() -> None:
    """Nothing: an environment installed before the `numba_extensions` entry point was
    removed from pyproject.toml still calls it on numba's first compile (until
    `pip install -e .` again); helpers need no registration."""


def _same_array(a):
    return a


@jitable(compiled=_same_array)
def as_floats(a) -> list:
    """The elements of a 1-d float array: Python floats here, the array when compiled."""
    return a.tolist()
