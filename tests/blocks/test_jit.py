"""blocks/_jit.py: `@jitable` only marks a helper; the engine's kernel compiler
(blocksim/accelerated/kernels.py) reads the mark. Nothing is registered with numba, and
numba does not import the block library (there is no `numba_extensions` entry point)."""

import os
import subprocess
import sys

import numpy as np

from blocks._jit import as_floats, jitable
from blocksim.accelerated.kernels import fingerprint, jitted
from blocksim.block import COMPILED_BODY

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))


def _twice(v):
    return 2.0 * v


def _checked_compiled(v):
    if v < 0.0:
        raise ValueError("negative")
    return v


def _checked(v):
    if v < 0.0:
        raise ValueError(f"negative: {v:g} ({object()!r})")   # numba cannot compile this
    return v


def uses_helpers(t, u, x, d):
    v = as_floats(u[0])
    return _twice(v[0]) + _checked(v[1])


def test_jitable_returns_the_function_and_only_marks_it():
    marked = jitable(_twice)
    assert marked is _twice and getattr(_twice, COMPILED_BODY) is _twice
    jitable(compiled=_checked_compiled)(_checked)
    assert getattr(_checked, COMPILED_BODY) is _checked_compiled
    assert _checked(1.5) == 1.5   # the Python body is unchanged


def test_the_engine_compiles_the_marked_body():
    """as_floats is a list in Python and the array itself compiled; _checked's compiled
    body is _checked_compiled's (its Python one cannot compile). 2·1.5 + 4 = 7."""
    jitable(compiled=_checked_compiled)(_checked)
    u = (np.array([1.5, 4.0]),)
    assert uses_helpers(0.0, u, None, None) == 7.0
    assert jitted(uses_helpers)(0.0, u, None, None) == 7.0
    assert as_floats(u[0]) == [1.5, 4.0]
    assert isinstance(jitted(as_floats)(u[0]), np.ndarray)
    assert fingerprint(as_floats) != fingerprint(uses_helpers)


def test_numba_does_not_import_the_block_library():
    """A process that compiles with numba and never imports `blocks` has no `blocks`
    module (numba's entry points do not name it)."""
    code = ("import sys, numba; numba.njit(lambda v: v + 1.0)(1.0); "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'blocks'))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=300, check=True).stdout
    assert out.strip() == "[]"
