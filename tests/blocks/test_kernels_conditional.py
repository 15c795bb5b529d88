"""The kernels of If, SwitchCase and Merge compiled by numba give the Python values (the
normal mode's, which tests/blocksim/test_conditional.py checks against analytic answers)."""

import numpy as np

import blocks
from kernel_check import assert_compiled_equals_python


def test_if_conditions_compiled_give_the_evaluators_truth():
    """Truth and the first condition that holds, at points on each side of the conditions
    (the expected values: the restricted evaluator's, run as Python)."""
    block = blocks.If(conditions=["u1 > 0 and u2 < -1", "sin(u1) + abs(u2) >= 1", "t > 2"],
                      inputs=2)
    for t, u in ((0.0, (1.0, -2.0)), (0.0, (-0.5, 3.0)), (3.0, (-0.1, 0.0)),
                 (0.0, (-0.1, 0.0))):
        assert_compiled_equals_python(block, "zero_crossings", t, u, None, None, -1.0)
        assert_compiled_equals_python(block, "modes", t, u, None, None, -1.0)
    assert block.modes(0.0, (-0.1, 0.0), None, None, -1.0) == 3.0   # else
    assert list(block.zero_crossings(3.0, (-0.1, 0.0), None, None, -1.0)) == [-1.0, -1.0, 1.0]


def test_switch_case_and_action_outputs_compiled():
    block = blocks.SwitchCase(cases=[0, [1, 3], 2])
    for u in (-0.7, 0.0, 1.9, 2.0, 3.5, 7.0, -1.0):
        assert_compiled_equals_python(block, "modes", 0.0, (u,), None, None, -1.0)
        assert_compiled_equals_python(block, "zero_crossings", 0.0, (u,), None, None, -1.0)
    # rounded toward zero: −0.7 is case 0 (the first), 3.5 is 3 (the second), 7 the default
    assert [block.modes(0.0, (u,), None, None, -1.0) for u in (-0.7, 3.5, 7.0)] == [0.0, 1.0, 3.0]
    for m in (-1.0, 0.0, 1.0):
        assert_compiled_equals_python(block, "case2", 0.0, (0.0,), None, None, m)


def test_merge_output_compiled():
    block = blocks.Merge(inputs=3, initial=[1.0, 2.0])
    u = (np.array([0.5, 0.25]), np.array([-1.0, 3.0]), np.array([4.0, 5.0]))
    for m in (-1.0, 0.0, 2.0):
        got = assert_compiled_equals_python(block, "outputs", 0.0, u, None, None, m)
    assert list(got) == [4.0, 5.0]
    scalar = blocks.Merge(inputs=2, initial=7.0)
    assert assert_compiled_equals_python(scalar, "outputs", 0.0, (1.0, 2.0), None, None,
                                         -1.0) == 7.0
