"""The order-N Padé approximation of a pure delay e^(−sτ), as a state space."""

from __future__ import annotations

from math import factorial

import numpy as np
from scipy.signal import tf2ss


def pade_coefficients(tau: float, order: int):
    """(num, den) of the [N/N] Padé approximant of e^(−sτ), highest power first:
    c_k = (2N − k)! N! / ((2N)! k! (N − k)!), num = Σ c_k (−sτ)^k, den = Σ c_k (sτ)^k."""
    n = int(order)
    c = [factorial(2 * n - k) * factorial(n) / (factorial(2 * n) * factorial(k) * factorial(n - k))
         for k in range(n + 1)]
    num = np.array([c[k] * (-tau) ** k for k in range(n + 1)])[::-1]
    den = np.array([c[k] * tau ** k for k in range(n + 1)])[::-1]
    return num / den[0], den / den[0]


def pade_state_space(tau: float, order: int, channels: int = 1):
    """(A, B, C, D) of the approximation, repeated for `channels` independent elements."""
    if order == 0:
        return (np.zeros((0, 0)), np.zeros((0, channels)), np.zeros((channels, 0)),
                np.eye(channels))
    A, B, C, D = tf2ss(*pade_coefficients(tau, order))
    eye = np.eye(channels)
    return np.kron(eye, A), np.kron(eye, B), np.kron(eye, C), np.kron(eye, D)
