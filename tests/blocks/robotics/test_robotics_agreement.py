"""The two independent paths agree: symbolic (Lagrange, generated code) vs numeric
(recursive Newton–Euler + composite rigid body). Expected values: the other path.

Tolerance: 1e-10 relative to the size of the quantity (1 + its largest entry); for
q̈ the error of a linear solve scales with cond(M), so that bound is cond(M)·1e-13.
"""

import numpy as np
import pytest

from blocks.robotics import puma560


def close(a, b, tol=1e-10):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    err = np.abs(a - b).max() / (1.0 + np.abs(b).max())
    assert err < tol, f"relative error {err:.2e}"


def random_sea(rng, scale=1.0):
    s = np.concatenate([rng.normal(0, 0.2, 3), rng.normal(0, 2.0, 3)])  # rad, m
    return np.concatenate([s, rng.normal(0, 0.3, 6), rng.normal(0, 1.0, 6)]) * scale


def check_pair(sym, num, rng, trials=5):
    n = sym.n
    for trial in range(trials):
        q, qd, qdd = rng.normal(0, 1.0, (3, n))
        tau = rng.normal(0, 100.0, n)
        f = rng.normal(0, 20.0, 6)
        close(sym.fkine(q), num.fkine(q))
        close(sym.jacobian(q), num.jacobian(q))
        close(sym.mass_matrix(q), num.mass_matrix(q))
        close(sym.coriolis(q, qd), num.coriolis(q, qd))
        close(sym.gravity_load(q), num.gravity_load(q))
        close(sym.tip_velocity(q, qd), num.tip_velocity(q, qd))
        cond = np.linalg.cond(num.mass_matrix(q))
        for sea in (None, random_sea(rng)):
            for f_ext in (None, f[:3], f):
                close(sym.inverse_dynamics(q, qd, qdd, sea, f_ext),
                      num.inverse_dynamics(q, qd, qdd, sea, f_ext))
                a_s, l_s = sym.forward_dynamics_with_load(q, qd, tau, sea, f_ext)
                a_n, l_n = num.forward_dynamics_with_load(q, qd, tau, sea, f_ext)
                close(a_s, a_n, max(1e-10, cond * 1e-13))
                close(sym.forward_dynamics(q, qd, tau, sea, f_ext), a_s, 1e-15)
                close(l_s, l_n, max(1e-10, cond * 1e-13))
            close(sym.load_force(q, qd, qdd, sea), num.load_force(q, qd, qdd, sea))


def test_hat_arm_paths_agree(hat_pair, rng):
    check_pair(*hat_pair, rng, trials=10)


def test_hat_arm_without_mount_offset_paths_agree(rng):
    from blocks.robotics import hat_arm
    check_pair(hat_arm("symbolic", mount=False), hat_arm("numeric", mount=False), rng)


@pytest.mark.slow
def test_puma560_paths_agree(rng):
    # Cold cache: the 6-DOF derivation plus code generation (several seconds).
    mount = np.eye(4)
    mount[:3, 3] = (2.0, -1.0, 4.0)
    check_pair(puma560("symbolic", mount=mount, payload=2.5),
               puma560("numeric", mount=mount, payload=2.5), rng)
