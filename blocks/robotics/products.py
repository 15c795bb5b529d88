"""Small matrix products for kernel helpers: numpy's @ in Python, plain loops where
compiled (numba compiles BLAS's matmul slowly, once per memory layout of its arguments,
and warns on the strided views a frame's rotation is). Equal to rounding."""

from __future__ import annotations

import numpy as np

from blocks._jit import jitable


def _matmul_compiled(A, B):
    out = np.zeros((A.shape[0], B.shape[1]))
    for i in range(A.shape[0]):
        for k in range(A.shape[1]):
            a = A[i, k]
            for j in range(B.shape[1]):
                out[i, j] += a * B[k, j]
    return out


def _matvec_compiled(A, v):
    out = np.zeros(A.shape[0])
    for i in range(A.shape[0]):
        for k in range(A.shape[1]):
            out[i] += A[i, k] * v[k]
    return out


def _vecmat_compiled(v, A):
    out = np.zeros(A.shape[1])
    for k in range(A.shape[0]):
        for j in range(A.shape[1]):
            out[j] += v[k] * A[k, j]
    return out


def _dot_compiled(a, b):
    s = 0.0
    for k in range(a.size):
        s += a[k] * b[k]
    return s


@jitable(compiled=_matmul_compiled)
def matmul(A, B):
    """A·B for 2-d A, B."""
    return A @ B


@jitable(compiled=_matvec_compiled)
def matvec(A, v):
    """A·v for a 2-d A and a 1-d v."""
    return A @ v


@jitable(compiled=_vecmat_compiled)
def vecmat(v, A):
    """vᵀ·A for a 1-d v and a 2-d A."""
    return v @ A


@jitable(compiled=_dot_compiled)
def dot(a, b):
    """a·b for 1-d a, b (a float)."""
    return a @ b
