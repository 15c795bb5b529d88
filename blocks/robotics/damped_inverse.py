"""The damped least-squares inverse of a 3×n Jacobian (Chiaverini's singular region):
J⁺_λ·v with each small singular value damped on its own (blocks/control/resolved_rate.py
states the law). A kernel helper: plain numpy that numba also compiles (blocks/_jit.py).
"""

from __future__ import annotations

import numpy as np

from blocks._jit import jitable


@jitable
def damped_solve(J, v, threshold, damping):
    """J⁺_λ·v for a 3×n J; threshold ε and damping λ in J's units."""
    if J.shape == (3, 3):
        # σ_min = |det J|/(σ1·σ2) >= |det J|/‖J‖_F²: when that bound clears ε no singular
        # value is damped and J⁺_λ = J⁻¹ exactly, so skip the SVD (the common case)
        det = np.linalg.det(J)
        if abs(det) >= threshold * float(np.sum(J * J)):
            return np.linalg.solve(J, v)
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    lam2 = damping * damping * np.maximum(0.0, 1.0 - (s / threshold) ** 2)
    return Vt.T @ (s / (s * s + lam2) * (U.T @ v))
