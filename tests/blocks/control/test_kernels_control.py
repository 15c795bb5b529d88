"""The control blocks' kernels (block contract point 11) compile under numba and give the
values of the same functions in Python (the normal mode, which the other control tests
validate): Accommodation with scalar and matrix admittance, inside and outside its
deadband, below and above its velocity limit; ResolvedRate's outputs, and its damped
inverse away from a singularity (the written-out 3×3 inverse) and at one (the SVD)."""

import numpy as np
import pytest
from kernel_check import assert_compiled_equals_python

from blocks.control import Accommodation, ResolvedRate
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
