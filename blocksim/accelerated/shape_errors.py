"""numba's error for a slice assigned from an array of another shape, cheap to compile.

Every array-from-array slice assignment numba compiles (`y[:] = y_new`, `R[j] = row`)
carries a branch that raises ValueError on a shape mismatch. numba 0.6x builds that
message with the shapes in it (`ol_raise_with_shape_context_cpu`: f-strings, str() of
integers, joins), and compiling that string code costs 2.5–3 s of CPU the first time a
process compiles any such assignment (measured: a function doing `a[:] = b` 3.2 s in a
fresh process, the same as a loop 0.7 s) — most of a small diagram's first compile.

In blocksim's compiled code the branch never decides a message a user reads: a pass that
raises is evaluated again in the normal mode (accelerated/context.py), whose numpy says
what went wrong. So `install()` gives numba's CPU overload the body of its generic-target
one — the same ValueError, a fixed message — by replacing the overload function's code
in place (the registered template calls that function object). A numba whose overload
has another name or shape is left as it is.
"""

from __future__ import annotations

MESSAGE = "cannot assign slice from input of different size"   # numba's generic one

_installed: list = []


def _light(src_shapes, index_shape):
    from numba.core import types   # the code runs as arrayobj's function: imports its own
    if (isinstance(src_shapes, types.UniTuple) and isinstance(index_shape, types.UniTuple)
            and src_shapes.dtype == index_shape.dtype
            and isinstance(src_shapes.dtype, types.Integer)):
        def impl(src_shapes, index_shape):
            raise ValueError("cannot assign slice from input of different size")
        return impl
    return None


def install() -> None:
    """Make numba's CPU overload of the shape-mismatch error the light one (once)."""
    if _installed:
        return
    _installed.append(True)
    from numba.np import arrayobj
    overload = getattr(arrayobj, "ol_raise_with_shape_context_cpu", None)
    code = getattr(overload, "__code__", None)
    if code is None or code.co_freevars or code.co_argcount != 2:
        return
    overload.__code__ = _light.__code__
