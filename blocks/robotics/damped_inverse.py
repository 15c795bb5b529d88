"""The damped least-squares inverse of a 3×n Jacobian (Chiaverini's singular region):
J⁺_λ·v with each small singular value damped on its own (blocks/control/resolved_rate.py
states the law). A kernel helper: plain numpy that numba also compiles (blocks/_jit.py).
"""

from __future__ import annotations

import numpy as np

from blocks._jit import jitable


def _sum_of_squares_compiled(J):
    """Σ J_ij² in C order, as numba's np.sum(J * J) adds it, without the temporary."""
    s = 0.0
    for i in range(J.shape[0]):
        for j in range(J.shape[1]):
            s += J[i, j] * J[i, j]
    return s


@jitable(compiled=_sum_of_squares_compiled)
def sum_of_squares(J):
    """Σ J_ij² (the squared Frobenius norm)."""
    return float(np.sum(J * J))


@jitable
def damped_solve(J, v, threshold, damping):
    """J⁺_λ·v for a 3×n J; threshold ε and damping λ in J's units."""
    if J.shape == (3, 3):
        # σ_min = |det J|/(σ1·σ2) >= |det J|/‖J‖_F²: when that bound clears ε no singular
        # value is damped and J⁺_λ = J⁻¹ exactly, so skip the SVD (the common case).
        # J⁻¹ = adj(J)/det J written out: numba compiles LAPACK's det and solve slowly
        a, b, c = J[0, 0], J[0, 1], J[0, 2]
        d, e, f = J[1, 0], J[1, 1], J[1, 2]
        g, h, k = J[2, 0], J[2, 1], J[2, 2]
        A, B, C = e * k - f * h, f * g - d * k, d * h - e * g      # cofactors of row 0
        det = a * A + b * B + c * C
        if abs(det) >= threshold * sum_of_squares(J):
            x, y, z = v[0], v[1], v[2]
            return np.array(((A * x + (c * h - b * k) * y + (b * f - c * e) * z) / det,
                             (B * x + (a * k - c * g) * y + (c * d - a * f) * z) / det,
                             (C * x + (b * g - a * h) * y + (a * e - b * d) * z) / det))
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    lam2 = damping * damping * np.maximum(0.0, 1.0 - (s / threshold) ** 2)
    return Vt.T @ (s / (s * s + lam2) * (U.T @ v))
