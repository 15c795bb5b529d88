"""HumanOperator's kernels (block contract point 11) compile under numba and give the
values of the same functions in Python (the normal mode, validated against the
impedance law in test_human_operator.py): scalar and matrix gains, a moving and a
still hand."""

import numpy as np
import pytest
from kernel_check import assert_compiled_equals_python

from blocks.human import HumanOperator

HAND, HAND_V = np.array([1.9, 0.1, 1.25]), np.array([0.05, -0.02, 0.1])
TIP, TIP_V = np.array([1.88, 0.0, 1.2]), np.array([0.01, 0.03, -0.02])
K = np.array([[500.0, 20.0, 0.0], [20.0, 400.0, 0.0], [0.0, 0.0, 600.0]])


@pytest.mark.parametrize("gains", [{}, {"stiffness": K, "damping": 0.1 * K},
                                   {"stiffness": 300.0, "damping": 0.1 * K}])
def test_human_operator(gains):
    moving = HumanOperator(hand_velocity_input=True, **gains)
    assert_compiled_equals_python(moving, "outputs", 0.0, (HAND, HAND_V, TIP, TIP_V), None, None)
    still = HumanOperator(**gains)
    assert_compiled_equals_python(still, "outputs", 0.0, (HAND, TIP, TIP_V), None, None)
