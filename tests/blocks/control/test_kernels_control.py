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


NUMERIC_POSES = (HAT_HOME.copy(), np.array([0.2, 0.4, 0.0]))   # away from, at the singularity


def test_resolved_rate_numeric_arm():
    """A numeric arm's planner (numeric_kinematics.py's DH products) equals the symbolic
    arm's generated kinematics (independent) to 1e-12, away from the singularity and at
    it (its kernels compiled: the slow test below, ~7 s of compiling)."""
    planner = ResolvedRate(arm=hat_arm(method="numeric"), q0=HAT_HOME)
    reference = ResolvedRate(arm=hat_arm(method="symbolic"), q0=HAT_HOME)
    v = (np.array([0.1, 0.2, -0.3]),)
    for q in NUMERIC_POSES:
        outputs = planner.kernels["outputs"](0.0, v, q, None)
        for got, want in zip(outputs, reference.kernels["outputs"](0.0, v, q, None)):
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(planner.kernels["derivatives"](0.0, v, q, None),
                                   reference.kernels["derivatives"](0.0, v, q, None),
                                   rtol=1e-9, atol=1e-15)


@pytest.mark.slow
def test_resolved_rate_numeric_arm_compiled():
    planner = ResolvedRate(arm=hat_arm(method="numeric"), q0=HAT_HOME)
    v = (np.array([0.1, 0.2, -0.3]),)
    for q in NUMERIC_POSES:
        assert_compiled_equals_python(planner, "outputs", 0.0, v, q, None)
        assert_compiled_equals_python(planner, "derivatives", 0.0, v, q, None, rtol=1e-9)


HOME_TIP = np.array([1.88, 0.0, 1.20])   # HAT_MODEL.md: q = (0°, 61.64°, −83.97°)


@pytest.mark.parametrize("method", ["numeric", "symbolic"])
def test_inverse_kinematics_kernel_in_python_is_the_solver(method):
    """Normal mode: the kernel gives inverse_kinematics' value exactly and raises its
    errors (the compiled comparisons are slow tests: ~10 s of compiling each)."""
    arm = hat_arm(method=method)
    kernel = kernels_of(InverseKinematics(arm=arm, q_guess=HAT_HOME))["outputs"]
    guess = np.array([0.0, 1.0, -1.0])
    q = kernel(0.0, (HOME_TIP,), None, guess)
    np.testing.assert_array_equal(q, inverse_kinematics(arm, HOME_TIP, guess))
    np.testing.assert_allclose(np.degrees(q), [0.0, 61.64, -83.97], atol=0.01)
    with pytest.raises(InverseKinematicsError, match=r"^inverse_kinematics: tip \(5, 0, 1\) m "
                                                     r"is out of reach: it is 5\.099 m"):
        kernel(0.0, (np.array([5.0, 0.0, 1.0]),), None, guess)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["numeric", "symbolic"])
def test_inverse_kinematics_compiled(method):
    """Warm-started (output and update, from the last solution) and from q_guess; the
    HAT home tip solved to the closed form's q — compiled as in Python."""
    arm = hat_arm(method=method)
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


@pytest.mark.slow
def test_a_numeric_arms_compiled_kinematics_are_its_own():
    """The DH products compiled (numeric_kinematics.py) against NumericDynamics' fkine and
    Jacobian, for revolute and prismatic joints, a twist and a tool offset."""
    import types

    from blocks.robotics import Link, SerialArm
    tool = np.eye(4)
    tool[:3, 3] = (0.1, 0.0, 0.05)
    arm = SerialArm([Link(0.3, np.pi / 2, 0.5), Link(0.0, -np.pi / 2, 0.2, joint="prismatic"),
                     Link(0.4, 0.3, 0.0, offset=0.2)], tool=tool)
    kernel = kernels_of(InverseKinematics(arm=arm, q_guess=[0.1, 0.3, 0.2]))["outputs"]

    def probe(q):
        return tool_position(q), position_jacobian(q)   # noqa: F821 - the kernel's globals
    both = compiled(types.FunctionType(probe.__code__, kernel.function.__globals__, "probe"))
    q = np.array([0.2, 0.35, -0.4])
    p, J = both(q)
    np.testing.assert_allclose(p, arm.fkine(q)[:3, 3], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(J, arm.jacobian(q)[:3], rtol=1e-12, atol=1e-15)


def test_an_inverse_kinematics_block_pickles_for_a_studys_worker():
    """A study sends its Diagram to workers: the block loads where the kernels' run-time
    module does not exist (removed here) and makes its kernels again (same value)."""
    import pickle
    import sys

    from blocks.robotics import numeric_kinematics
    block = InverseKinematics(arm=hat_arm(), q_guess=HAT_HOME)
    data = pickle.dumps(block)
    module = block.kernels["outputs"].function.__module__
    del sys.modules[module]
    numeric_kinematics._made.clear()
    loaded = pickle.loads(data)
    guess = np.array([0.0, 1.0, -1.0])
    np.testing.assert_array_equal(loaded.kernels["outputs"](0.0, (HOME_TIP,), None, guess),
                                  inverse_kinematics(hat_arm(), HOME_TIP, guess))
    assert module in sys.modules
