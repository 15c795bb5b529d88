"""Fcn's kernel (block contract point 11, blocks/_fcn_kernel.py): the evaluator-checked
expression translated into a function numba compiles. The expected values are the
restricted evaluator's (blocksim/files/expressions.py: Fcn's normal mode, which its own
tests check against hand values); kernel_check compares the compiled translation with
them. Few distinct expressions in the fast tier: each is one numba compile."""

import numpy as np
import pytest

from blocks import Fcn
from blocksim import ExpressionError
from kernel_check import assert_compiled_equals_python, kernels_of

V = np.array([0.5, -2.0, 3.0])

SCALAR = ("k * sin(u) + u ** 2 - (0.1 if u > 0 and not t > 5 else -0.1) + clip(u, -1, 1)"
          " + atan2(u, 1) + mod(u, 0.3) + int(u) // 2 + min(u, 2) + max(u, -2, 0.5) + pi"
          " + (0 < u < 1) - abs(-u) / 4 % 3")
VECTOR = "[u[1], -u[-1], sum(u * a) + norm(u) + min(u) + mean(u)] + (u > 0) * 2.0 + u[0:3] ** 2"


def test_a_scalar_expression_compiled_gives_the_evaluators_values():
    """Both branches of the conditional and of the comparisons, t on either side of 5."""
    block = Fcn(expression=SCALAR, parameters={"k": 2.0})
    for u, t in ((0.3, 1.0), (-1.7, 1.0), (2.5, 6.0)):
        assert_compiled_equals_python(block, "outputs", t, (u,), None, None)


def test_a_vector_expression_compiled_gives_the_evaluators_values():
    block = Fcn(expression=VECTOR, parameters={"a": [1.0, 2.0, 3.0]})
    assert_compiled_equals_python(block, "outputs", 0.0, (V,), None, None)
    assert_compiled_equals_python(block, "outputs", 0.0, (-V,), None, None)


@pytest.mark.slow
@pytest.mark.parametrize("expression, shape", [
    ("round(u) + floor(u) + ceil(u) + sign(u) + deg2rad(u) + degrees(u) + log2(abs(u) + 1)",
     ()),
    ("sqrt(exp(u) + log(2) + log10(3)) + hypot(u, 2) + tan(u) + cosh(u) - tanh(u)", ()),
    ("float(u > 0 or u < -1) + e - prod(u)", ()),
    ("cross(u, [1, 0, 0]) + max(u)", (3,)),
    ("u[1:] * 2 if t > 1 else -u[:2]", (3,)),
    ("u[0, 1] + u[1][0] + sum(u[:, 1])", (2, 2)),
])
def test_more_functions_compiled_give_the_evaluators_values(expression, shape):
    block = Fcn(expression=expression)
    value = np.linspace(-0.8, 0.9, int(np.prod(shape))).reshape(shape) if shape else 0.4
    for t in (0.5, 2.0):
        assert_compiled_equals_python(block, "outputs", t, (value,), None, None)


@pytest.mark.parametrize("expression, shape", [
    ("u @ u", (3,)),            # a matrix product
    ("zeros(3) + u", (3,)),     # an array made by a function
    ("u[int(t)]", (3,)),        # a computed index
    ("dot(u, u)", (3,)),
    ("u[0]", ()),               # an index of a scalar: the evaluator's error, at run time
    ("u if t > 1 else 0.0", (3,)),   # branches of different shapes
])
def test_what_the_translation_does_not_cover_keeps_the_evaluator(expression, shape):
    """No kernel: the block's outputs() (the evaluator) is its callback (the accelerated
    mode calls it back, with a warning)."""
    block = Fcn(expression=expression)
    assert block.shape_kernels((shape,)) == {}
    assert kernels_of(block) == {}


def test_in_python_the_kernel_is_the_evaluator_with_its_errors():
    """The normal mode's values and messages are the evaluator's (as before kernels)."""
    block = Fcn(expression="k / (u - 0.5)", parameters={"k": 2.0})
    kernel = block.shape_kernels(((),))["outputs"]
    assert kernel(0.0, (1.5,), None, None) == 2.0
    with pytest.raises(ExpressionError, match=r"^cannot evaluate 'k / \(u - 0.5\)': "
                                              r"ZeroDivisionError: float division by zero$"):
        kernel(0.0, (0.5,), None, None)


def test_the_generated_code_names_only_engine_identifiers():
    """The translation writes its own names (u0, p0, ...): a parameter's name from a file
    is never part of the compiled code; the parameters' values are arguments, so
    expressions that differ only in values share one function."""
    one = Fcn(expression="gain_from_file * u", parameters={"gain_from_file": 2.0})
    other = Fcn(expression="gain_from_file * u", parameters={"gain_from_file": -3.0})
    k1, k2 = one.shape_kernels(((),))["outputs"], other.shape_kernels(((),))["outputs"]
    assert k1.function is k2.function and k1.params == (2.0,) and k2.params == (-3.0,)
    translated = k1.function.__globals__["translated"]
    code = translated.__code__
    assert "gain_from_file" not in code.co_names + code.co_varnames
    assert code.co_varnames == ("t", "u", "x", "d", "p0", "u0")
    assert translated(0.0, (1.5,), None, None, 2.0) == 3.0
