"""Fcn at the edges of its kernel (blocks/_fcn_kernel.py, issue 27 items 3 and 10), in
both modes: whole numbers beyond int64 and max/min of many arguments. The expected
values are numpy's and Python's own (np.max, np.min, float(int(v))); the normal mode's
values are the restricted evaluator's."""

import warnings

import numpy as np
import pytest

from blocks import Clock, Constant, Fcn, Integrator
from blocksim import Diagram, SimulationError, simulate

from mode_check import both

ARGS = np.random.default_rng(27).normal(size=300) * 1e3   # 300 arguments


def test_max_and_min_of_300_arguments_in_both_modes():
    """Before: the translation nested one np.maximum per argument, 300 parentheses deep,
    and `check` and normal-mode runs died of "SyntaxError: too many nested parentheses".
    Now a balanced tree, 9 deep, compiled (no fallback)."""
    items = ", ".join(f"u[{i}]" for i in range(len(ARGS)))
    d = Diagram("many_arguments")
    d.add("c", Constant(value=ARGS))
    for name in ("max", "min"):
        block = Fcn(expression=f"{name}({items})")
        assert block.shape_kernels(((len(ARGS),),)) != {}   # translated, not left over
        d.add(name, block)
        d.connect("c.out", f"{name}.in")
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # no fallback warning: the kernels are compiled
        normal, accelerated = both(d, t_final=0.1, solver="rk4", dt=0.05)
    for r in (normal, accelerated):
        np.testing.assert_array_equal(r["max.out"], np.full(3, np.max(ARGS)))
        np.testing.assert_array_equal(r["min.out"], np.full(3, np.min(ARGS)))
    assert accelerated.stats["mode"] == "accelerated"


def int_diagram():
    """int() of 1e20 (beyond int64's 9.22e18), of -2.5e19, of -0.5 and of -u/2, and from
    0.5 s on of an infinity."""
    d = Diagram("whole_numbers")
    d.add("clock", Clock())
    d.add("big", Fcn(expression="int(1e20 * (1 + u)) * 0.5 + int(-2.5e19 + u) - int(-0.5)"))
    d.add("inf", Fcn(expression="int((u > 0.5) * 1e308 * 10)"))
    d.add("zero", Fcn(expression="int(-0.5 * u)"))
    d.add("x", Integrator())
    d.connect("clock.out", "big.in")
    d.connect("clock.out", "zero.in")
    d.connect("clock.out", "inf.in")
    d.connect("inf.out", "x.in")
    return d


def test_int_beyond_int64_and_of_an_infinity_in_both_modes():
    """Before: the compiled int() was numba's int64, and int(1e20) gave -9.22e18 with
    exit 0. Now the same whole number as Python's int (float(int(v)) is v truncated,
    exactly, whatever its size), and int() of an infinity the evaluator's error in both
    modes, at the same time, naming the block."""
    d = int_diagram()
    assert Fcn(expression="int(u)").shape_kernels(((),)) != {}   # int() is compiled
    failures = {}
    for mode in ("normal", "accelerated"):
        with pytest.raises(SimulationError) as info:
            simulate(d, t_final=1.0, solver="rk4", dt=0.25, mode=mode)
        failures[mode] = info.value
    n, a = failures["normal"], failures["accelerated"]
    assert n.block == a.block == "inf"
    assert n.time == a.time == 0.625   # the first stage past 0.5 s: the step 0.5 → 0.75
    assert str(a) == str(n)
    assert "OverflowError: cannot convert float infinity to integer" in str(a)
    t = n.result.t
    np.testing.assert_array_equal(t, [0.0, 0.25, 0.5])
    expected = [float(int(1e20 * (1 + v))) * 0.5 + float(int(-2.5e19 + v)) - float(int(-0.5))
                for v in t]
    for r in (n.result, a.result):
        np.testing.assert_array_equal(r["big.out"], expected)
        np.testing.assert_array_equal(r["zero.out"], 0.0)
        assert not np.signbit(r["zero.out"]).any()   # int(-0.25) is 0, not -0.0


@pytest.mark.parametrize("expression", ["int(u) + int(2 * u)", "int(u) * (u > 0)",
                                        "abs(int(u))", "-int(u) // int(3 * u)"])
def test_whole_number_arithmetic_is_left_to_the_evaluator(expression):
    """Python's int is exact where a float rounds (int(a) + int(b) beyond 2**53) and
    numpy's abs(int) an int64: no translation, the evaluator computes it."""
    assert Fcn(expression=expression).shape_kernels(((),)) == {}
