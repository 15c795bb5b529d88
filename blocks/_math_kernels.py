"""Kernels (block contract point 11) of the element-wise math blocks: Product, Abs,
MathFunction and Trig.

A scalar signal is a float and goes through `math` (as the blocks always did), an array
through numpy; `isinstance(v, float)` picks the branch, and numba prunes the other when
it compiles the kernel for the signal's type. The function is chosen by a code, one of
the names' positions in UNARY, BINARY and TRIG.
"""

from __future__ import annotations

import math

import numpy as np

from ._util import UNSET

UNARY = ("exp", "log", "log10", "pow10", "sqrt", "square", "reciprocal")
BINARY = ("pow", "mod", "rem", "hypot")
TRIG = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh",
        "acosh", "atanh")


def product_two(t, u, x, d, divide_first, divide_second):
    a = 1.0 / u[0] if divide_first else u[0]
    return a / u[1] if divide_second else a * u[1]


def product_three(t, u, x, d, divide_first, divide_second, divide_third):
    y = product_two(t, u, x, d, divide_first, divide_second)
    return y / u[2] if divide_third else y * u[2]


def product_many(t, u, x, d, divides):
    """One input, or more than three of one type (the compiled code indexes a
    homogeneous tuple)."""
    y = 1.0 / u[0] if divides[0] else u[0]
    for i in range(1, len(divides)):
        y = y / u[i] if divides[i] else y * u[i]
    return y


def abs_modes(t, u, x, d, m):
    v = u[0]
    if isinstance(v, float):
        return 1.0 if v >= 0 else -1.0
    return np.where(np.asarray(v) >= 0, 1.0, -1.0)


def abs_out(t, u, x, d, m):
    v = u[0]
    if isinstance(m, float):
        if m == UNSET:
            return abs(v)
        return v if m > 0 else -v
    return np.where(m == UNSET, np.abs(v), m * v)


def abs_crossings(t, u, x, d, m):
    return np.asarray(u[0], dtype=np.float64).ravel()


def _unary_scalar(v, code):
    if code == 0:
        return math.exp(v)
    if code == 1:
        return math.log(v)
    if code == 2:
        return math.log10(v)
    if code == 3:
        return 10.0 ** v
    if code == 4:
        return math.sqrt(v)
    if code == 5:
        return v * v
    return 1.0 / v


def _unary_array(v, code):
    if code == 0:
        return np.exp(v)
    if code == 1:
        return np.log(v)
    if code == 2:
        return np.log10(v)
    if code == 3:
        return np.power(10.0, v)
    if code == 4:
        return np.sqrt(v)
    if code == 5:
        return np.square(v)
    return np.reciprocal(v)


def unary(t, u, x, d, code):
    v = u[0]
    if isinstance(v, float):
        return _unary_scalar(v, code)
    return _unary_array(v, code)


def _binary_scalar(a, b, code):
    if code == 0:
        return a ** b
    if code == 1:
        return a % b
    if code == 2:
        return float(np.fmod(a, b))   # math.fmod, which numba lacks
    return math.hypot(a, b)


def _binary_array(a, b, code):
    if code == 0:
        return np.power(a, b)
    if code == 1:
        return np.mod(a, b)
    if code == 2:
        return np.fmod(a, b)
    return np.hypot(a, b)


def binary(t, u, x, d, code):
    a, b = u[0], u[1]
    if isinstance(a, float):
        if isinstance(b, float):
            return _binary_scalar(a, b, code)
    return _binary_array(a, b, code)


def _trig_scalar(v, code):
    if code == 0:
        return math.sin(v)
    if code == 1:
        return math.cos(v)
    if code == 2:
        return math.tan(v)
    if code == 3:
        return math.asin(v)
    if code == 4:
        return math.acos(v)
    if code == 5:
        return math.atan(v)
    if code == 6:
        return math.sinh(v)
    if code == 7:
        return math.cosh(v)
    if code == 8:
        return math.tanh(v)
    if code == 9:
        return math.asinh(v)
    if code == 10:
        return math.acosh(v)
    return math.atanh(v)


def _trig_array(v, code):
    if code == 0:
        return np.sin(v)
    if code == 1:
        return np.cos(v)
    if code == 2:
        return np.tan(v)
    if code == 3:
        return np.arcsin(v)
    if code == 4:
        return np.arccos(v)
    if code == 5:
        return np.arctan(v)
    if code == 6:
        return np.sinh(v)
    if code == 7:
        return np.cosh(v)
    if code == 8:
        return np.tanh(v)
    if code == 9:
        return np.arcsinh(v)
    if code == 10:
        return np.arccosh(v)
    return np.arctanh(v)


def trig(t, u, x, d, code):
    v = u[0]
    if isinstance(v, float):
        return _trig_scalar(v, code)
    return _trig_array(v, code)


def atan2(t, u, x, d):
    a, b = u[0], u[1]
    if isinstance(a, float):
        if isinstance(b, float):
            return math.atan2(a, b)
    return np.arctan2(a, b)
