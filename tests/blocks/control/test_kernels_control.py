"""The control blocks' kernels (block contract point 11) compile under numba and give the
values of the same functions in Python (the normal mode, which the other control tests
validate): Accommodation with scalar and matrix admittance, inside and outside its
deadband, below and above its velocity limit; ResolvedRate's outputs, and its damped
inverse away from a singularity (the written-out 3×3 inverse) and at one (the SVD)."""

import numpy as np
import pytest
from kernel_check import assert_compiled_equals_python, compiled, kernels_of

from blocks.control import (Accommodation, InverseKinematics, InverseKinematicsError, ResolvedRate,
                            inverse_kinematics)
from blocks.robotics.presets import HAT_HOME, hat_arm

LOAD = np.array([0.0, 0.0, -2224.0])
MATRIX = np.array([[3e-5, 1e-6, 0.0], [0.0, 2e-5, 0.0], [1e-6, 0.0, 4e-5]])


@pytest.mark.parametrize("admittance", [3e-5, MATRIX])
def test_accommodation(admittance):
    # net force α·F_h + F_load: 0.5 N (inside a 1 N deadband), then ~2.2 kN (outside; the
    # velocity then exceeds 0.05 m/s and is limited)
    for human in (np.array([0.005, 0.0, 22.24]), np.array([10.0, -5.0, 44.48])):
        for params in ({}, {"deadband": 1.0, "velocity_limit": 0.05}):
            acc = Accommodation(amplification=100.0, admittance=admittance, **params)
            assert_compiled_equals_python(acc, "outputs", 0.0, (human, LOAD),
                                          None, None)


def test_resolved_rate_outputs():
    planner = ResolvedRate(arm=hat_arm(method="symbolic"), q0=HAT_HOME)
    assert_compiled_equals_python(planner, "outputs", 0.0, (np.zeros(3),), HAT_HOME.copy(),
                                  None)


def test_resolved_rate_damped_inverse():
    planner = ResolvedRate(arm=hat_arm(method="symbolic"), q0=HAT_HOME)
    v = (np.array([0.1, 0.2, -0.3]),)
    assert_compiled_equals_python(planner, "derivatives", 0.0, v, HAT_HOME.copy(), None)
    # the elbow straight (q3 = 0): J_v is singular, the SVD branch damps it
    q = np.array([0.2, 0.4, 0.0])
    assert_compiled_equals_python(planner, "derivatives", 0.0, v, q, None, rtol=1e-9)


HOME_TIP = np.array([1.88, 0.0, 1.20])   # HAT_MODEL.md: q = (0°, 61.64°, −83.97°)


def test_inverse_kinematics_kernel_in_python_is_the_solver():
    """Normal mode: the kernel (a symbolic arm's) gives inverse_kinematics' value exactly
    and raises its errors (the compiled comparison is a slow test: ~10 s of compiling)."""
    arm = hat_arm(method="symbolic")
    kernel = kernels_of(InverseKinematics(arm=arm, q_guess=HAT_HOME))["outputs"]
    guess = np.array([0.0, 1.0, -1.0])
    q = kernel(0.0, (HOME_TIP,), None, guess)
    np.testing.assert_array_equal(q, inverse_kinematics(arm, HOME_TIP, guess))
    np.testing.assert_allclose(np.degrees(q), [0.0, 61.64, -83.97], atol=0.01)
    with pytest.raises(InverseKinematicsError, match=r"^inverse_kinematics: tip \(5, 0, 1\) m "
                                                     r"is out of reach: it is 5\.099 m"):
        kernel(0.0, (np.array([5.0, 0.0, 1.0]),), None, guess)


@pytest.mark.slow
def test_inverse_kinematics_with_a_symbolic_arm():
    """Warm-started (output and update, from the last solution) and from q_guess; the
    HAT home tip solved to the closed form's q — compiled as in Python."""
    arm = hat_arm(method="symbolic")
    tip = (HOME_TIP,)
    warm = InverseKinematics(arm=arm, q_guess=[0.0, 1.0, -1.0])
    got = assert_compiled_equals_python(warm, "outputs", 0.0, tip, None, HAT_HOME.copy(),
                                        rtol=1e-9)
    np.testing.assert_allclose(np.degrees(got), [0.0, 61.64, -83.97], atol=0.01)
    assert_compiled_equals_python(warm, "update", 0.0, tip, None, np.array([0.0, 1.0, -1.0]),
                                  rtol=1e-9)
    cold = InverseKinematics(arm=arm, q_guess=[0.2, 0.8, -1.2], warm_start=False)
    assert_compiled_equals_python(cold, "outputs", 0.0, tip, None, None, rtol=1e-9)


@pytest.mark.slow
def test_inverse_kinematics_kernel_refuses_what_python_refuses():
    """Out of reach (beyond the 3.0 m bound, and behind a closest point), a non-finite tip:
    Python raises the solver's messages with numbers, compiled code a constant one (the
    normal mode's re-run then names the block)."""
    arm = hat_arm(method="symbolic")
    kernel = kernels_of(InverseKinematics(arm=arm, q_guess=HAT_HOME))["outputs"]
    fast = compiled(kernel.function)
    for tip, error in ((np.array([5.0, 0.0, 1.0]), InverseKinematicsError),
                       (np.array([np.nan, 0.0, 1.0]), ValueError)):
        with pytest.raises(error, match="^inverse_kinematics: tip"):
            kernel(0.0, (tip,), None, HAT_HOME.copy())
        with pytest.raises(ValueError, match="normal mode's message"):
            fast(0.0, (tip,), None, HAT_HOME.copy(), *kernel.params)
