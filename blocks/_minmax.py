"""MinMax's kernels (block contract point 11).

`s` is +1.0 for max, −1.0 for min: the selected candidate is the first one with the
largest s·value (np.argmax of s·values is np.argmin of the values for min), and the
zero-crossing signal of candidate i is s·(value_i − selected), which rises through 0
when it overtakes (−1 for the selected one itself, which watches nothing).

One input: the candidates are its elements. Several inputs: they are stacked into
one row per input, broadcast to the output's shape; `stack_two` and `stack_three`
unpack a tuple of mixed scalars and arrays by constant indices (numba indexes a tuple
by a variable only when its items have one type), so more inputs must be all scalars
or all arrays of one shape.
"""

from __future__ import annotations

import numpy as np

from ._util import UNSET, flat


def _zeros(v):
    if isinstance(v, float):
        return 0.0
    return np.zeros(v.shape)


def _row(v, ref):
    """v broadcast to the shape of `ref` (an array), flattened."""
    if isinstance(v, float):
        return np.full(ref.shape, v).ravel()
    return np.ravel(np.broadcast_to(v, ref.shape))


def stack_two(u):
    ref = _zeros(u[0]) + _zeros(u[1])
    if isinstance(ref, float):
        return np.array([[u[0]], [u[1]]]), ref
    rows = np.empty((2, ref.size))
    rows[0] = _row(u[0], ref)
    rows[1] = _row(u[1], ref)
    return rows, ref


def stack_three(u):
    ref = _zeros(u[0]) + _zeros(u[1]) + _zeros(u[2])
    if isinstance(ref, float):
        return np.array([[u[0]], [u[1]], [u[2]]]), ref
    rows = np.empty((3, ref.size))
    rows[0] = _row(u[0], ref)
    rows[1] = _row(u[1], ref)
    rows[2] = _row(u[2], ref)
    return rows, ref


def _broadcast_zeros(u):
    ref = _zeros(u[0])
    for i in range(1, len(u)):
        ref = ref + _zeros(u[i])
    return ref


def stack_many(u):
    ref = _broadcast_zeros(u)    # (a name assigned once: numba prunes the branch below)
    if isinstance(ref, float):
        rows = np.empty((len(u), 1))
        for i in range(len(u)):
            rows[i, 0] = u[i]
        return rows, ref
    rows = np.empty((len(u), ref.size))
    for i in range(len(u)):
        rows[i] = _row(u[i], ref)
    return rows, ref


def _best(rows, j, s):
    """np.argmax(s·rows[:, j]) (the first NaN, else the first largest), written out:
    numba compiles loops of scalars several times faster than array expressions."""
    k, best = 0, s * rows[0, j]
    if best != best:
        return 0
    for r in range(1, rows.shape[0]):
        v = s * rows[r, j]
        if v != v:
            return r
        if v > best:
            k, best = r, v
    return k


def _selected(rows, s):
    """The selected row of each column (an int array)."""
    k = np.empty(rows.shape[1], dtype=np.int64)
    for j in range(rows.shape[1]):
        k[j] = _best(rows, j, s)
    return k


def _decided(rows, s, m):
    """The held selection, or the one decided now if any is unset (an int array)."""
    if np.any(flat(m) == UNSET):
        return _selected(rows, s)
    return flat(m).astype(np.int64)


def _pick(rows, k):
    y = np.empty(rows.shape[1])
    for j in range(rows.shape[1]):
        y[j] = rows[k[j], j]
    return y


def _crossings(rows, s, m):
    k = flat(m)
    g = np.empty(rows.shape)
    for j in range(rows.shape[1]):
        i = int(k[j]) if k[j] >= 0 else 0
        for r in range(rows.shape[0]):
            g[r, j] = s * (rows[r, j] - rows[i, j])
        g[i, j] = -1.0
    return g.ravel()


# ---- one input: its elements ----------------------------------------------------------------

def _elements(u):
    return flat(u[0]).reshape(-1, 1)    # one row per element


def elements_modes(t, u, x, d, m, s):
    return float(_best(_elements(u), 0, s))


def elements_out(t, u, x, d, m, s):
    rows = _elements(u)
    k = _best(rows, 0, s) if m == UNSET else int(m)
    return float(rows[k, 0])


def elements_crossings(t, u, x, d, m, s):
    return _crossings(_elements(u), s, m)


# ---- several inputs, element-wise: one kernel per way of stacking them -------------------

def _modes(rows, ref, s):
    k = _selected(rows, s).astype(np.float64)
    if isinstance(ref, float):
        return k[0]
    return k.reshape(ref.shape)


def _out(rows, ref, s, m):
    y = _pick(rows, _decided(rows, s, m))
    if isinstance(ref, float):
        return y[0]
    return y.reshape(ref.shape)


def two_modes(t, u, x, d, m, s):
    return _modes(*stack_two(u), s)


def two_out(t, u, x, d, m, s):
    return _out(*stack_two(u), s, m)


def two_crossings(t, u, x, d, m, s):
    return _crossings(stack_two(u)[0], s, m)


def three_modes(t, u, x, d, m, s):
    return _modes(*stack_three(u), s)


def three_out(t, u, x, d, m, s):
    return _out(*stack_three(u), s, m)


def three_crossings(t, u, x, d, m, s):
    return _crossings(stack_three(u)[0], s, m)


def many_modes(t, u, x, d, m, s):
    return _modes(*stack_many(u), s)


def many_out(t, u, x, d, m, s):
    return _out(*stack_many(u), s, m)


def many_crossings(t, u, x, d, m, s):
    return _crossings(stack_many(u)[0], s, m)


# (modes, outputs, zero crossings) by the number of inputs
KERNELS = {1: (elements_modes, elements_out, elements_crossings),
           2: (two_modes, two_out, two_crossings),
           3: (three_modes, three_out, three_crossings)}
MANY = (many_modes, many_out, many_crossings)
