"""1-D tables as kernels (block contract point 11): FromTable and Lookup1D.

A table is arrays made at setup: breakpoints `xp` (n,), values `fp` (n, ...) (one row
per breakpoint), the midpoints for 'nearest', the cubic spline's coefficients `c`
(4, n−1; scipy's not-a-knot CubicSpline, evaluated here as scipy's PPoly evaluates it,
bit for bit). A scalar x uses the segment formulas, an array x numpy's vectorised ones,
as the blocks always did (they round differently at the last breakpoint).
"""

from __future__ import annotations

import numpy as np

from ._util import UNSET, flat


def segment(x, xp):
    """The number of breakpoints at or below scalar x (0 .. n; bisect_right, as
    np.searchsorted(xp, x, "right"), written out: numba compiles it several times faster)."""
    lo, hi = 0, xp.size
    while lo < hi:
        mid = (lo + hi) // 2
        if x < xp[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


def interpolate(x, k, xp, fp):
    """The linear value at scalar x on segment k (the end segments extend outside)."""
    i = min(max(k - 1, 0), xp.size - 2)
    w = (x - xp[i]) / (xp[i + 1] - xp[i])
    return fp[i] + w * (fp[i + 1] - fp[i])


def interpolate_held(x, k, xp, fp):
    """As `interpolate`, holding the end values outside the breakpoints."""
    if k == 0:
        return fp[0]
    if k == xp.size:
        return fp[xp.size - 1]
    return interpolate(x, k, xp, fp)


def interpolate_many(v, xp, fp):
    """Linear values at the elements of array v (scalar-valued tables), extrapolating."""
    x = flat(v)
    i = np.clip(np.searchsorted(xp, x, side="right") - 1, 0, xp.size - 2)
    x0, f0 = xp[i], fp[i]
    y = f0 + (x - x0) / (xp[i + 1] - x0) * (fp[i + 1] - f0)
    return y.reshape(np.shape(v))


def spline_at(x, xp, c):
    """The cubic spline's value at scalar x (its end polynomials extend outside)."""
    i = min(max(segment(x, xp) - 1, 0), xp.size - 2)
    z = x - xp[i]
    y, power = 0.0, 1.0
    for j in range(4):
        y = y + c[3 - j, i] * power
        power = power * z
    return y


# ---- Lookup1D's kernels: out = table(in), a scalar or element-wise -------------------------
# (a kernel for each: numba would type the other's branch before dropping it, seconds)

def lookup_linear(t, u, x, d, xp, fp):
    return interpolate(u[0], segment(u[0], xp), xp, fp)


def lookup_linear_many(t, u, x, d, xp, fp):
    return interpolate_many(u[0], xp, fp)


def lookup_linear_held(t, u, x, d, xp, fp):
    return interpolate_held(u[0], segment(u[0], xp), xp, fp)


def lookup_linear_held_many(t, u, x, d, xp, fp):
    return interpolate_many(np.clip(u[0], xp[0], xp[-1]), xp, fp)


def lookup_nearest(t, u, x, d, mid, fp):
    return fp[segment(u[0], mid)]


def lookup_nearest_many(t, u, x, d, mid, fp):
    v = u[0]
    return fp[np.searchsorted(mid, flat(v), side="right")].reshape(v.shape)


def lookup_cubic(t, u, x, d, xp, c, lo, hi):
    """lo, hi: the input's clip range (±inf: extrapolate)."""
    return spline_at(min(max(u[0], lo), hi), xp, c)


def lookup_cubic_many(t, u, x, d, xp, c, lo, hi):
    v = u[0]
    values = flat(np.clip(v, lo, hi))
    y = np.empty(values.size)
    for j in range(values.size):
        y[j] = spline_at(values[j], xp, c)
    return y.reshape(v.shape)


LOOKUPS = {  # (method, clip) -> (scalar kernel, array kernel)
    ("linear", True): (lookup_linear_held, lookup_linear_held_many),
    ("linear", False): (lookup_linear, lookup_linear_many),
    ("nearest", True): (lookup_nearest, lookup_nearest_many),
    ("nearest", False): (lookup_nearest, lookup_nearest_many),
    ("cubic", True): (lookup_cubic, lookup_cubic_many),
    ("cubic", False): (lookup_cubic, lookup_cubic_many)}


# ---- FromTable's kernels: out = table(t), the segment held as a mode (or not) --------------

def _held(t, m, xp):
    return segment(t, xp) if m == UNSET else int(m)


def table_modes(t, u, x, d, m, xp, fp):
    return float(segment(t, xp))


def table_hold(t, u, x, d, m, xp, fp):
    """Zero-order: the last sample at or before t (the first before it)."""
    k = _held(t, m, xp)
    return fp[k - 1 if k else 0]


def table_linear(t, u, x, d, m, xp, fp):
    return interpolate(t, _held(t, m, xp), xp, fp)


def table_linear_held(t, u, x, d, m, xp, fp):
    return interpolate_held(t, _held(t, m, xp), xp, fp)


def table_hold_unlocated(t, u, x, d, xp, fp):
    return table_hold(t, u, x, d, UNSET, xp, fp)


def table_linear_unlocated(t, u, x, d, xp, fp):
    return table_linear(t, u, x, d, UNSET, xp, fp)


def table_linear_held_unlocated(t, u, x, d, xp, fp):
    return table_linear_held(t, u, x, d, UNSET, xp, fp)


# ---- LookupND's kernel: multilinear on a grid, scalar inputs ---------------------------------

def grid_linear(t, u, x, d, bp, starts, strides, table, lo, hi):
    """The multilinear value at the point u (one float per dimension k: breakpoints
    bp[starts[k]:starts[k+1]], clipped to [lo[k], hi[k]]) in the flat row-major table,
    reduced axis by axis from the cell's 2^N corners (as numpy reduces the cell)."""
    n = len(u)
    base, w = 0, np.empty(n)
    for k in range(n):
        v = min(max(u[k], lo[k]), hi[k])
        g = bp[starts[k]:starts[k + 1]]
        i = min(max(segment(v, g) - 1, 0), g.size - 2)
        w[k] = (v - g[i]) / (g[i + 1] - g[i])
        base += i * strides[k]
    size = 2 ** n
    corners = np.empty(size)
    for c in range(size):
        offset = base
        for k in range(n):
            if (c >> (n - 1 - k)) & 1:
                offset += strides[k]
        corners[c] = table[offset]
    for k in range(n):
        size //= 2
        for j in range(size):
            corners[j] = corners[j] + w[k] * (corners[size + j] - corners[j])
    return corners[0]
