"""ManipulatorDynamics' kernels (block contract point 11) compile under numba and give the
values of the same functions in Python (the normal mode), and the compiled dynamics agree
with the independent Newton–Euler implementation (method="numeric", numeric.py).

A one-link arm keeps the fast test's compile short (its generated code is small; the
kernels are the same for every arm); a two-link arm with both wrench sizes, the joint
stops (numba compiles LAPACK's solve for them) and the HAT arm are slow tests."""

import numpy as np
import pytest
from kernel_check import assert_compiled_equals_python

from blocks.robotics import Link, ManipulatorDynamics, SerialArm, hat_arm
from blocks.robotics.presets import HAT_HOME

SEA = np.linspace(-0.05, 0.08, 18)          # a ship in motion: every sea-state signal nonzero
WRENCH = np.array([3.0, -2.0, 5.0, 0.4, -0.2, 0.1])


def one_link(method="symbolic"):
    mount = np.eye(4)
    mount[:3, 3] = (1.0, 0.5, 2.0)
    return SerialArm([Link(a=0.6, alpha=0.4, d=0.3, mass=4.0, com=(-0.3, 0.0, 0.0),
                           inertia=np.diag([0.01, 0.1, 0.1]))],
                     mount=mount, payload=1.5, method=method)


def two_link(method="symbolic"):
    links = [Link(a=0.6, alpha=np.pi / 2, d=0.3, mass=4.0, com=(-0.3, 0.0, 0.0),
                  inertia=np.diag([0.01, 0.1, 0.1])),
             Link(a=0.5, alpha=0.0, d=0.0, mass=2.0, com=(-0.25, 0.0, 0.0))]
    mount = np.eye(4)
    mount[:3, 3] = (1.0, 0.5, 2.0)
    return SerialArm(links, mount=mount, payload=1.5, method=method)


def check_kernels(arm, numeric_arm, x, tau, sizes):
    n = arm.n
    for size in sizes:
        block = ManipulatorDynamics(arm=arm, q0=x[:n], f_ext_size=size)
        u = (tau, SEA, WRENCH[:size])
        dynamics = assert_compiled_equals_python(block, "cache dynamics", 0.0, u, x, None)
        assert_compiled_equals_python(block, "outputs", 0.0, u, x, None)
        assert_compiled_equals_python(block, "derivatives", 0.0, u, x, None, dynamics)
        assert_compiled_equals_python(block, "load_force", 0.0, u, x, None, dynamics)
        # the independent implementation: Newton–Euler and composite rigid body
        qdd, load = numeric_arm.forward_dynamics_with_load(x[:n], x[n:], *u)
        np.testing.assert_allclose(dynamics[0], qdd, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(dynamics[1], load, rtol=1e-9, atol=1e-12)


def test_one_link_kernels_in_python_and_compiled():
    check_kernels(one_link(), one_link("numeric"), np.array([0.3, -0.8]), np.array([2.0]), (3,))


@pytest.mark.slow
def test_two_link_kernels_with_both_wrench_sizes():
    check_kernels(two_link(), two_link("numeric"), np.array([0.3, -0.8, 0.5, -0.2]),
                  np.array([2.0, -1.5]), (3, 6))


def test_stop_crossings():
    block = ManipulatorDynamics(arm=two_link(), q0=[0.3, -0.8], q_min=[-1.0, -np.inf],
                                q_max=[1.0, 0.0])
    got = assert_compiled_equals_python(block, "zero_crossings", 0.0, (),
                                        np.array([0.3, -0.8, 0.5, -0.2]), None)
    np.testing.assert_array_equal(got, [0.3 - 1.0, -0.8, 0.3 + 1.0, np.inf])


@pytest.mark.slow
def test_joint_stops_in_python_and_compiled():
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 0.0])
    block = ManipulatorDynamics(arm=two_link(), q0=[0.3, -0.8], q_min=lo, q_max=hi)
    free_arm = ManipulatorDynamics(arm=two_link(), q0=[0.3, -0.8])
    M_of = two_link("numeric").mass_matrix
    locked_seen = set()
    for x in (np.array([0.3, 0.0, 0.5, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]),
              np.array([-1.0, -1.0, 0.0, 0.0]), np.array([0.3, -0.5, 0.5, 0.1])):
        for tau in ([0.0, 40.0], [80.0, -40.0], [-80.0, 40.0]):
            u = (np.array(tau), SEA, WRENCH[:3])
            qdd, _ = assert_compiled_equals_python(block, "cache dynamics", 0.0, u, x, None)
            # expected: a joint on a stop that the free q̈ and q̇ push into is held, the
            # others solve M_ff·q̈_f = (M·q̈_free)_f (the same joint forces)
            a = free_arm.cache_args("derivatives", 0.0, u, x, None)[0][0]
            q, qd = x[:2], x[2:]
            locked = ((q >= hi) & (a > 0) & (qd >= 0)) | ((q <= lo) & (a < 0) & (qd <= 0))
            locked_seen.add(tuple(locked))
            M = M_of(q)
            free = ~locked
            expected = np.zeros(2)
            if free.any():
                expected[free] = np.linalg.solve(M[np.ix_(free, free)], (M @ a)[free])
            np.testing.assert_allclose(qdd, expected, rtol=1e-9, atol=1e-12)
    assert len(locked_seen) >= 3         # free, one joint locked, both locked


@pytest.mark.slow
def test_hat_arm_kernels_agree_with_newton_euler():
    arm = hat_arm(method="symbolic")
    block = ManipulatorDynamics(arm=arm, q0=HAT_HOME)
    x = np.r_[HAT_HOME, 0.1, -0.2, 0.3]
    u = (np.array([100.0, 2000.0, -500.0]), SEA, WRENCH[:3])
    qdd, load = assert_compiled_equals_python(block, "cache dynamics", 0.0, u, x, None)
    assert_compiled_equals_python(block, "outputs", 0.0, u, x, None)
    expected = hat_arm(method="numeric").forward_dynamics_with_load(x[:3], x[3:], *u)
    np.testing.assert_allclose(qdd, expected[0], rtol=1e-9)
    np.testing.assert_allclose(load, expected[1], rtol=1e-9)


# ---- a numeric arm: numeric.py's Newton–Euler over the arm's arrays, compiled ----------

def check_numeric_kernels(x, tau, sizes, make_arm=one_link, compile=True, **stops):
    """The numeric arm's kernels compiled = Python (the normal mode), and their values
    those of the symbolic arm's generated code (Lagrange, independent) to 1e-9."""
    n = x.size // 2
    for size in sizes:
        u = (tau, SEA, WRENCH[:size])
        block = ManipulatorDynamics(arm=make_arm("numeric"), q0=x[:n], f_ext_size=size,
                                    **stops)
        symbolic = ManipulatorDynamics(arm=make_arm(), q0=x[:n], f_ext_size=size, **stops)
        if compile:
            dynamics = assert_compiled_equals_python(block, "cache dynamics", 0.0, u, x, None)
            outputs = assert_compiled_equals_python(block, "outputs", 0.0, u, x, None)
        else:
            dynamics = block.cache_args("derivatives", 0.0, u, x, None)[0]
            outputs = block.kernels["outputs"](0.0, u, x, None)
        expected = symbolic.cache_args("derivatives", 0.0, u, x, None)[0]
        for got, want in zip(dynamics + outputs,
                             expected + symbolic.kernels["outputs"](0.0, u, x, None)):
            np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)


def test_numeric_kernels_in_python():
    """The short version of the next test (no compile): the kernels' Python values, both
    wrench sizes, against the symbolic arm's."""
    check_numeric_kernels(np.array([0.3, -0.8, 0.5, -0.2]), np.array([2.0, -1.5]), (3, 6),
                          two_link, compile=False)


@pytest.mark.slow
def test_one_link_numeric_kernels_in_python_and_compiled():
    """~20 s of compiling (numba's numpy overloads for the Newton–Euler arrays)."""
    check_numeric_kernels(np.array([0.3, -0.8]), np.array([2.0]), (3,))


@pytest.mark.slow
def test_two_link_numeric_kernels_with_both_wrench_sizes():
    check_numeric_kernels(np.array([0.3, -0.8, 0.5, -0.2]), np.array([2.0, -1.5]), (3, 6),
                          two_link)


def test_numeric_joint_stops_in_python():
    """The short version of the next test: the stops kernel's Python values, joint 1 on
    its upper stop and pushed into it (held: q̈_1 = 0)."""
    x, u = np.array([1.0, 0.0, 0.0, 0.0]), (np.array([80.0, -40.0]), SEA, WRENCH[:3])
    stops = {"q_min": np.array([-1.0, -1.0]), "q_max": np.array([1.0, 0.0])}
    check_numeric_kernels(x, u[0], (3,), two_link, compile=False, **stops)
    block = ManipulatorDynamics(arm=two_link("numeric"), q0=x[:2], **stops)
    qdd = block.cache_args("derivatives", 0.0, u, x, None)[0][0]
    assert qdd[0] == 0.0 and qdd[1] != 0.0


@pytest.mark.slow
def test_numeric_joint_stops_in_python_and_compiled():
    """On a stop, pushed into it, and free: the numeric arm's stops kernel as the
    symbolic arm's (the expected values of test_joint_stops_in_python_and_compiled)."""
    stops = {"q_min": np.array([-1.0, -1.0]), "q_max": np.array([1.0, 0.0])}
    for x in (np.array([0.3, 0.0, 0.5, 0.0]), np.array([1.0, 0.0, 0.0, 0.0]),
              np.array([-1.0, -1.0, 0.0, 0.0])):
        for tau in ([0.0, 40.0], [80.0, -40.0]):
            check_numeric_kernels(x, np.array(tau), (3,), two_link, **stops)
