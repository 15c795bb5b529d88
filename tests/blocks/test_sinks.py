"""Sinks: logging with decimation, Stop and Assertion at located instants."""

import numpy as np
import pytest

import blocks
from blocksim import AssertionFailure

from stdlib_helpers import run


def test_scope_and_to_workspace_log_with_decimation():
    r = run({"s": blocks.Sine(), "w": blocks.ToWorkspace("wave", decimation=3),
             "sc": blocks.Scope()}, [("s", "w", "sc")], 1.0, solver="rk4", dt=0.1)
    np.testing.assert_array_equal(r.time_of("wave"), r.t[::3])
    np.testing.assert_array_equal(r["wave"], np.sin(r.t[::3]))
    np.testing.assert_array_equal(r["sc"], r["s.out"])        # default name: the block path


def test_terminator_caps_an_output():
    r = run({"s": blocks.Sine(), "x": blocks.Terminator()}, [("s", "x")], 1.0, solver="rk4",
            dt=0.5)
    assert len(r.t) == 3


def test_stop_ends_the_run_where_its_input_becomes_nonzero():
    r = run({"c": blocks.Fcn("t >= 1.5"), "z": blocks.Constant(0.0), "stop": blocks.Stop(),
             "i": blocks.Integrator()}, [("z", "c"), ("c", "stop"), ("z", "i")], 5.0,
            solver="rk45")
    assert r.stats["stopped_by"].startswith("Stop block: input nonzero at t = 1.5")
    assert abs(r.t[-1] - 1.5) < 1e-8
    # nonzero from the start: the run ends at once
    r = run({"c": blocks.Constant(1.0), "stop": blocks.Stop(), "i": blocks.Integrator()},
            [("c", "stop"), ("c", "i")], 5.0, solver="rk45")
    assert r.t[-1] == 0.0


def test_assertion_fails_with_its_message_and_the_partial_result():
    parts = {"one": blocks.Constant(1.0), "x": blocks.Integrator(),
             "ok": blocks.Fcn("u < 2"), "a": blocks.Assertion("x stays below 2")}
    wires = [("one", "x"), ("x", "ok"), ("ok", "a")]
    with pytest.raises(AssertionFailure, match=r"Assertion: x stays below 2 \(condition is zero "
                                               r"at t = 2") as info:
        run(parts, wires, 5.0, solver="rk45")
    assert abs(info.value.time - 2.0) < 1e-8
    assert info.value.result is not None and info.value.result.t[-1] <= 2.0 + 1e-8
    parts["a"] = blocks.Assertion("x stays below 2", enabled=False)
    assert run(parts, wires, 5.0, solver="rk45")["x.out"][-1] == pytest.approx(5.0)
