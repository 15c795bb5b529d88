"""Does a block's kernel (block contract point 11) compile under numba in nopython mode
and give the Python value? The accelerated mode's equal-results rule, block by block:
the expected value is the same function run as plain Python (the normal mode)."""

import contextlib
import os

import numpy as np

from blocksim.accelerated.kernels import jitted
from blocksim.block import Kernel

_compiled: dict = {}


def kernels_of(block) -> dict[str, Kernel]:
    """Every kernel `block` declares: its callbacks by name, outputs with a Kernel calc by
    port name, cache entries with a Kernel compute as 'cache NAME'."""
    found = dict(block.kernels)
    found.update({p.name: p.calc for p in block.output_ports if isinstance(p.calc, Kernel)})
    found.update({f"cache {c.name}": c.compute for c in block.caches
                  if isinstance(c.compute, Kernel)})
    return found


def compiled(function):
    """numba.njit(function) as the accelerated mode compiles it (the module-level helper
    functions it calls compiled with it): the accelerated mode's own dispatcher, its
    machine code in the checked disk cache (kernels.py; BLOCKSIM_CACHE, one for the
    suite: tests/conftest.py), so each signature compiles once, not once per test run."""
    if function not in _compiled:
        _compiled[function] = jitted(function)
    return _compiled[function]


def assert_compiled_equals_python(block, callback: str, *args, rtol: float = 1e-12):
    """The kernel of `callback` called with `args` (t, u, x, d[, m][, cache values]):
    compiled and plain Python agree to `rtol`, in shape and kind (a float stays a float)."""
    kernels = kernels_of(block)   # and those the inputs' shapes choose (shape_kernels)
    kernels.update(block.shape_kernels(tuple(np.shape(v) for v in args[1])))
    kernel = kernels[callback]
    expected = kernel(*args)
    with _optimised_as_in_a_run():
        got = compiled(kernel.function)(*args, *kernel.params)
    _assert_same(got, expected, rtol, f"{type(block).__name__}.{callback}")
    return got


@contextlib.contextmanager
def _optimised_as_in_a_run():
    """LLVM's level while a kernel compiles here: the accelerated mode's (program.py's
    LLVM_OPT, at which a run compiles the kernels its passes call), not numba's default 3,
    unless the user chose one (NUMBA_OPT)."""
    from numba.core import config

    from blocksim.accelerated.program import LLVM_OPT
    if "NUMBA_OPT" in os.environ:
        yield
        return
    saved, config.OPT = config.OPT, config._OptLevel(LLVM_OPT)
    try:
        yield
    finally:
        config.OPT = saved


def _assert_same(got, expected, rtol, where):
    if isinstance(expected, tuple):
        assert isinstance(got, tuple) and len(got) == len(expected), where
        for g, e in zip(got, expected):
            _assert_same(g, e, rtol, where)
        return
    assert np.shape(got) == np.shape(expected), (where, np.shape(got), np.shape(expected))
    assert isinstance(got, np.ndarray) == isinstance(expected, np.ndarray), (where, got, expected)
    np.testing.assert_allclose(got, expected, rtol=rtol, atol=0.0, err_msg=where)
