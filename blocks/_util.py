"""Small helpers shared by the block library: shapes, rates, linear systems, tables."""

from __future__ import annotations

import numpy as np

from blocksim import ShapeError
from blocksim.block import DIRECTIONS

# A discrete mode that has not been set yet (the block derives it from t and u).
UNSET = -1e300


def scalar_or_array(value):
    """A float for a 0-d array (fast Python arithmetic), else the array itself."""
    arr = np.asarray(value, dtype=float)
    return float(arr) if arr.ndim == 0 else arr


def flat(value):
    """A float or an array as a 1-D array (np.ravel in a form numba compiles for both)."""
    return np.ravel(np.asarray(value))


def clip(value, lower, upper):
    """np.clip for a float or an array, in a form numba compiles for both."""
    if isinstance(value, float):
        return min(max(value, lower), upper)
    return np.clip(value, lower, upper)


def first_input(t, u, x, d):
    """Kernel: out = the first input (a hold, a pass-through, a unit delay's update)."""
    return u[0]


def discrete_state(t, u, x, d):
    """Kernel: out = the discrete state (a unit delay's output)."""
    return d


def broadcast_shape(*shapes):
    """numpy's broadcast of the given shapes, as a tuple."""
    return tuple(np.broadcast_shapes(*shapes))


def like_input(name: str = "in"):
    """An output-shape spec: the shape of input `name`, or () while it is unknown (so a
    loop of shape-copying blocks through this one defaults to scalar signals)."""
    return lambda shapes: shapes.get(name, ())


def size_of(shape) -> int:
    """The number of elements of a shape."""
    return int(np.prod(shape, dtype=int))


def broadcast_jacobian(out_shape, in_shape, coef=1.0) -> np.ndarray:
    """d(out)/d(in), flattened row-major, of out = coef · in broadcast to out_shape."""
    n_out, n_in = size_of(out_shape), size_of(in_shape)
    cols = np.broadcast_to(np.arange(n_in).reshape(in_shape), out_shape).ravel()
    J = np.zeros((n_out, n_in))
    J[np.arange(n_out), cols] = np.broadcast_to(coef, out_shape).ravel()
    return J


def require_discrete(block, name: str = "sample_time"):
    """Fail unless the block's parameter `name` is a discrete sample time (period > 0)."""
    st = getattr(block, name)
    if not st.is_discrete:
        block.fail(name, f"must be a discrete period > 0 s (or [period, offset]), got {st}")


def broadcast_params(block, names, extra=()):
    """The broadcast shape of the named array parameters (and `extra` shapes), or fail."""
    shapes = [getattr(block, n).shape for n in names]
    try:
        return broadcast_shape(*shapes, *extra)
    except ValueError:
        listing = ", ".join(f"'{n}' {s}" for n, s in zip(names, shapes))
        block.fail(names[0], f"and the other parameters must broadcast together, got {listing}")


def shape_error(block, message):
    """A ShapeError naming the block type (raised from shape callables at compile)."""
    return ShapeError(f"{type(block).__name__}: {message}")


def crossed(before, after, direction):
    """Element-wise: did a signal go from `before` to `after` in `direction` ('rising',
    'falling' or 'either'; see `crossed_toward`)?"""
    return crossed_toward(before, after, DIRECTIONS[direction])


def crossed_toward(before, after, sign):
    """Element-wise: did a signal go from `before` to `after` rising (sign 1), falling
    (−1) or either way (0)? A kernel helper (block contract point 11).

    rising: from < 0 to >= 0, or from 0 to > 0 (falling mirrored), as zero crossings."""
    rising = ((before < 0) & (after >= 0)) | ((before == 0) & (after > 0))
    falling = ((before > 0) & (after <= 0)) | ((before == 0) & (after < 0))
    if sign > 0:
        return rising
    if sign < 0:
        return falling
    return rising | falling


def pending_signal(t, pending):
    """A zero-crossing signal that rises through 0 just after the instant `pending`.

    A trigger that changed across a sample hit or another block's event (where no zero
    crossing sees it) is noticed in update(), which stores that instant; this signal
    then fires an event at once in the next step."""
    if pending == UNSET:
        return -1.0
    return t - pending - 1e-12 * max(1.0, abs(pending))


# ---- transfer functions and state space ------------------------------------------------

def strip_leading_zeros(coeffs):
    coeffs = np.atleast_1d(np.asarray(coeffs, dtype=float))
    nz = np.flatnonzero(coeffs)
    return coeffs[nz[0]:] if nz.size else np.zeros(1)


def proper_tf(block, num, den, num_name="num", den_name="den"):
    """Normalised (num padded to len(den), monic den) of a proper rational function."""
    den = strip_leading_zeros(den)
    if den.size == 0 or not np.any(den):
        block.fail(den_name, f"must have a nonzero coefficient, got {np.asarray(den).tolist()}")
    num = strip_leading_zeros(num)
    if num.size > den.size:
        block.fail(num_name, f"has degree {num.size - 1} but '{den_name}' has degree "
                             f"{den.size - 1}: an improper transfer function cannot be simulated "
                             f"(its degree must not exceed the denominator's)")
    num = np.concatenate([np.zeros(den.size - num.size), num]) / den[0]
    return num, den / den[0]


def tf_to_ss(num, den, realization="controllable"):
    """(A, B, C, D) of num/den (both of length n+1, den monic) in canonical form.

    Controllable (Simulink's, scipy's tf2ss): A's first row is −den[1:], B = e1.
    Observable: the transpose (A', C', B', D)."""
    n = den.size - 1
    d0 = num[0]
    A = np.zeros((n, n))
    if n:
        A[0, :] = -den[1:]
        A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    if n:
        B[0, 0] = 1.0
    C = (num[1:] - d0 * den[1:]).reshape(1, n)
    D = np.array([[d0]])
    if realization == "observable":
        A, B, C = A.T.copy(), C.T.copy(), B.T.copy()
    return A, B, C, D


def check_state_space(block, A, B, C, D, x0=None, names=("A", "B", "C", "D")):
    """Validate the sizes of (A, B, C, D[, x0]); returns them as 2-D float arrays.

    A 1-D B is a column (one input), a 1-D C a row (one output), a scalar D is
    broadcast to (outputs, inputs). With an empty A the block is the static gain D."""
    na, nb, nc, nd = names
    A = np.asarray(A, dtype=float)
    A = np.zeros((0, 0)) if A.size == 0 else A.reshape(1, 1) if A.ndim == 0 else A
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        block.fail(na, f"must be a square matrix, got shape {A.shape}")
    n = A.shape[0]
    D = np.asarray(D, dtype=float)
    if n == 0:
        D = D.reshape(1, 1) if D.ndim == 0 else np.atleast_2d(D)
        p, m = D.shape
        return A, np.zeros((0, m)), np.zeros((p, 0)), D, np.zeros(0)
    B = np.asarray(B, dtype=float)
    B = B.reshape(1, 1) if B.ndim == 0 else B.reshape(-1, 1) if B.ndim == 1 else B
    if B.ndim != 2 or B.shape[0] != n:
        block.fail(nb, f"must have {n} rows (the size of {na}), got shape {B.shape}")
    C = np.asarray(C, dtype=float)
    C = C.reshape(1, 1) if C.ndim == 0 else C.reshape(1, -1) if C.ndim == 1 else C
    if C.ndim != 2 or C.shape[1] != n:
        block.fail(nc, f"must have {n} columns (the size of {na}), got shape {C.shape}")
    p, m = C.shape[0], B.shape[1]
    if D.ndim == 0:
        D = np.full((p, m), float(D))
    elif D.ndim == 1 and D.size == p * m:
        D = D.reshape(p, m)
    if D.shape != (p, m):
        block.fail(nd, f"must have shape {(p, m)} (rows of {nc} by columns of {nb}) or be a "
                       f"scalar, got shape {D.shape}")
    if x0 is not None:
        x0 = np.asarray(x0, dtype=float)
        if x0.size == 1:
            x0 = np.full(n, float(x0.reshape(-1)[0]))
        if x0.shape != (n,):
            block.fail("x0", f"must be a scalar or a vector of {n} values (the size of {na}), "
                             f"got shape {x0.shape}")
    return A, B, C, D, x0


# ---- 1-D tables -------------------------------------------------------------------------

def check_breakpoints(block, name, bp):
    bp = np.asarray(bp, dtype=float).ravel()
    if bp.size < 2:
        block.fail(name, f"needs at least 2 breakpoints, got {bp.size}")
    if np.any(np.diff(bp) <= 0):
        block.fail(name, f"must be strictly increasing, got {bp.tolist()[:10]}")
    return bp
