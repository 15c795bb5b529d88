"""S-functions and from_function: user callbacks as blocks."""

import numpy as np
import pytest

import blocks
from blocksim import AlgebraicLoopError, ParameterError

from stdlib_helpers import run


def test_sfunction_continuous_state_matches_the_closed_form():
    lag = blocks.SFunction(output=lambda t, u, x, d: float(x[0]), feedthrough=False,
                           derivative=lambda t, u, x, d: np.array([(u[0] - x[0]) / 0.5]),
                           x0=[0.0])
    r = run({"c": blocks.Constant(2.0), "f": lag}, [("c", "f")], 2.0, solver="rk45",
            rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(r["f.out1"], 2.0 * (1 - np.exp(-r.t / 0.5)), atol=1e-9)


def test_sfunction_discrete_update_and_named_ports():
    acc = blocks.SFunction(output=lambda t, u, x, d: (float(d[0]), 2 * u[1]),
                           update=lambda t, u, x, d: d + u[0], inports=["a", "b"],
                           outports={"total": None, "twice": None}, feedthrough=["b"],
                           d0=[0.0], sample_time=0.5)
    r = run({"one": blocks.Constant(1.0), "s": blocks.Sine(), "f": acc},
            [("one", "f.a"), ("s", "f.b")], 2.0, solver="rk4", dt=0.5)
    np.testing.assert_array_equal(r["f.total"], [0.0, 1.0, 2.0, 3.0, 4.0])
    np.testing.assert_allclose(r["f.twice"], 2 * np.sin(r.t))


def test_sfunction_feedthrough_declaration_decides_loops():
    echo = blocks.SFunction(output=lambda t, u, x, d: u[0])
    parts = {"e": blocks.Sum("+-"), "c": blocks.Constant(1.0), "f": echo}
    with pytest.raises(AlgebraicLoopError):
        run(parts, [("c", "e.in1"), ("e", "f"), ("f", "e.in2")], 1.0)


def test_from_function():
    blk = blocks.from_function(lambda a, b: a * b + 1.0, inputs=2)
    r = run({"a": blocks.Constant(3.0), "b": blocks.Sine(), "f": blk},
            [("a", "f.in1"), ("b", "f.in2")], 1.0, solver="rk4", dt=0.25)
    np.testing.assert_allclose(r["f.out"], 3.0 * np.sin(r.t) + 1.0)


def test_sfunction_bad_parameters():
    with pytest.raises(ParameterError, match=r"SFunction: parameter 'output' is required when "
                                             r"the block has output ports"):
        blocks.SFunction()
    with pytest.raises(ParameterError, match=r"SFunction: parameter 'derivative' is required "
                                             r"when x0 declares a continuous state"):
        blocks.SFunction(output=lambda t, u, x, d: 0.0, x0=[1.0])
