"""The restricted expression evaluator: what it computes, and what it refuses (by message)."""

import math

import numpy as np
import pytest

from blocksim import ExpressionError
from blocksim.files.expressions import Expression, evaluate


def test_arithmetic_functions_arrays_and_names():
    assert evaluate("sqrt(k / m)", {"k": 4.0, "m": 1.0}) == 2.0
    assert evaluate("2 ** 10") == 1024.0
    assert evaluate("7 // 2 + 7 % 2") == 4.0
    assert evaluate("pi / 2") == math.pi / 2
    assert np.array_equal(evaluate("[1, 2, 3] * 2"), [2.0, 4.0, 6.0])
    assert np.array_equal(evaluate("[[1, 0], [0, 2]] @ [3, 4]"), [3.0, 8.0])
    assert evaluate("u[1] if u[0] > 0 else -1", {"u": np.array([1.0, 5.0])}) == 5.0
    assert np.array_equal(evaluate("v[1:3]", {"v": np.arange(5.0)}), [1.0, 2.0])
    assert evaluate("max(1, 3, 2) + min([4, 5])") == 7.0
    assert evaluate("atan2(1, 1)") == pytest.approx(math.pi / 4)
    assert evaluate("1 < 2 and not false") is True
    # an expression is checked once and evaluated many times
    e = Expression("a * x + b")
    assert e.names == {"a", "x", "b"}
    assert e(a=2.0, x=3.0, b=1.0) == 7.0 and e(a=0.0, x=3.0, b=1.0) == 1.0


@pytest.mark.parametrize("text, message", [
    ("__import__('os')", "the name '__import__' is not allowed"),
    ("x.real", "attribute access '.real' is not allowed"),
    ("(lambda: 1)()", "calling anything but a named math function is not allowed"),
    ("'abc'", "the constant 'abc' is not allowed"),
    ("[i for i in v]", "'ListComp' is not allowed"),
    ("open('f')", "unknown function 'open'"),
    ("sin(x, key=1)", "keyword arguments is not allowed"),
    ("xx + 1", "unknown name 'xx' in expression 'xx + 1'. Did you mean 'x'?"),
    ("y + 1", "unknown name 'y' in expression 'y + 1'. Valid names: 'False', 'True', 'e'"),
    ("9 ** 9 ** 9", "is too large"),
    ("zeros(1e9)", "zeros() would make an array of 1000000000 elements (at most 1000000)"),
    ("1 +", "invalid expression '1 +'"),
    ("x[0.5]", "an index must be an integer"),
])
def test_refused_with_a_message_naming_the_problem(text, message):
    with pytest.raises(ExpressionError) as err:
        evaluate(text, {"x": np.array([1.0, 2.0]), "v": np.ones(3)})
    assert message in str(err.value)


def test_size_is_bounded():
    with pytest.raises(ExpressionError) as err:
        Expression("1" + " + 1" * 6000)
    assert "at most" in str(err.value)
    with pytest.raises(ExpressionError):
        Expression("(" * 300 + "1" + ")" * 300 + " + " + "-" * 200 + "1")


def test_allowed_names_are_checked_when_the_expression_is_made():
    with pytest.raises(ExpressionError) as err:
        Expression("k * u", allowed={"u", "t"})
    assert "unknown name 'k' in expression 'k * u'" in str(err.value)


def test_a_files_expression_is_made_once_for_the_names_it_may_read():
    # files/values.py keeps each checked expression per (text, names): the same text read
    # with the same names is the same object, and with other names it is checked again
    # (the unknown-name message above), never answered from another file's names
    from blocksim.files import values
    assert values.evaluate("k / m", {"k": 4.0, "m": 2.0}) == 2.0
    assert values._expression("k / m", frozenset({"k", "m"})) is \
        values._expression("k / m", frozenset({"m", "k"}))
    assert values.evaluate("k / m", {"k": 9.0, "m": 3.0}) == 3.0
    with pytest.raises(ExpressionError) as err:
        values.evaluate("k / m", {"m": 3.0})
    assert "unknown name 'k' in expression 'k / m'" in str(err.value)
