"""Signal routing, and rate transitions composing as Simulink's would."""

import numpy as np
import pytest

import blocks
from blocksim import ParameterError, ShapeError

from stdlib_helpers import at, run


def last(parts, wires, name):
    return run(parts, wires, 1.0, solver="rk4", dt=0.5)[name][-1]


def test_mux_flattens_and_joins():
    y = last({"a": blocks.Constant(1.0), "b": blocks.Constant([[2.0, 3.0], [4.0, 5.0]]),
              "c": blocks.Constant([6.0]), "m": blocks.Mux(3)},
             [("a", "m.in1"), ("b", "m.in2"), ("c", "m.in3")], "m.out")
    np.testing.assert_array_equal(y, [1, 2, 3, 4, 5, 6])


def test_demux_equal_parts_and_sizes():
    v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    r = run({"c": blocks.Constant(v), "d": blocks.Demux(3)}, [("c", "d")], 1.0, solver="rk4",
            dt=0.5)
    np.testing.assert_array_equal(r["d.out2"][-1], [3.0, 4.0])
    r = run({"c": blocks.Constant(v), "d": blocks.Demux([1, 4, 1])}, [("c", "d")], 1.0,
            solver="rk4", dt=0.5)
    assert r["d.out1"].shape == (len(r.t),)         # a part of size 1 is a scalar
    np.testing.assert_array_equal(r["d.out2"][-1], [2.0, 3.0, 4.0, 5.0])
    assert r["d.out3"][-1] == 6.0
    with pytest.raises(ShapeError, match=r"Demux: an input of 6 elements does not split into "
                                         r"4 equal parts"):
        run({"c": blocks.Constant(v), "d": blocks.Demux(4)}, [("c", "d")], 1.0)
    with pytest.raises(ParameterError, match=r"Demux: parameter 'split' expected a count >= 1 "
                                             r"or a list of sizes >= 1, got \[2, 0\]"):
        blocks.Demux([2, 0])


def test_selector():
    src = blocks.Constant([[10.0, 11.0, 12.0], [13.0, 14.0, 15.0]])
    assert last({"c": src, "s": blocks.Selector(4)}, [("c", "s")], "s.out") == 14.0
    np.testing.assert_array_equal(last({"c": src, "s": blocks.Selector([5, 0, 0])},
                                       [("c", "s")], "s.out"), [15.0, 10.0, 10.0])
    with pytest.raises(ShapeError, match=r"Selector: index 6 is out of range for an input of "
                                         r"6 elements"):
        last({"c": src, "s": blocks.Selector([6])}, [("c", "s")], "s.out")
    with pytest.raises(ParameterError, match=r"Selector: parameter 'indices' must be integers "
                                             r">= 0, got \[-1.0\]"):
        blocks.Selector([-1])


def test_concatenate():
    y = last({"a": blocks.Constant([1.0, 2.0]), "b": blocks.Constant(3.0),
              "c": blocks.Concatenate()}, [("a", "c.in1"), ("b", "c.in2")], "c.out")
    np.testing.assert_array_equal(y, [1.0, 2.0, 3.0])
    y = last({"a": blocks.Constant(np.eye(2)), "b": blocks.Constant([[5.0], [6.0]]),
              "c": blocks.Concatenate(axis=1)}, [("a", "c.in1"), ("b", "c.in2")], "c.out")
    np.testing.assert_array_equal(y, [[1.0, 0.0, 5.0], [0.0, 1.0, 6.0]])
    with pytest.raises(ShapeError, match=r"Concatenate: inputs of shapes"):
        last({"a": blocks.Constant(np.eye(2)), "b": blocks.Constant([[5.0, 6.0, 7.0]]),
              "c": blocks.Concatenate(axis=1)}, [("a", "c.in1"), ("b", "c.in2")], "c.out")


# ---- multi-rate ------------------------------------------------------------------------

def staircase(period):
    """A discrete signal at `period`: the time of its latest hit (Clock through a ZOH)."""
    return {"clk": blocks.Clock(), "src": blocks.ZeroOrderHold(period)}, [("clk", "src")]


def multirate(period_in, period_out, mode, solver="rk45", **options):
    parts, wires = staircase(period_in)
    parts.update(rt=blocks.RateTransition(period_out, mode, x0=-1.0), i=blocks.Integrator())
    wires += [("src", "rt"), ("rt", "i")]
    return run(parts, wires, 2.0, solver=solver, **options)


def latest_hit(t, period):
    """The latest multiple of `period` at or before t (t itself included)."""
    return np.floor(np.asarray(t) / period + 1e-9) * period


@pytest.mark.parametrize("fast, slow", [(0.1, 0.25), (0.25, 0.1)])
def test_rate_transition_hold(fast, slow):
    r = multirate(fast, slow, "hold")
    m = np.arange(int(2.0 / slow + 1e-9) + 1)
    t_out = m * slow                          # the output hits, as the engine computes them
    # at each output hit: the input's latest sample, taken at or before that instant
    np.testing.assert_allclose(at(r, "rt.out", t_out), latest_hit(t_out, fast), atol=1e-12)
    # held between output hits
    between = r.t[(r.t > 0) & (np.abs(r.t / slow - np.round(r.t / slow)) > 1e-6)]
    np.testing.assert_allclose(at(r, "rt.out", between),
                               latest_hit(latest_hit(between, slow), fast), atol=1e-12)


@pytest.mark.parametrize("fast, slow", [(0.1, 0.25), (0.25, 0.1)])
def test_rate_transition_delay(fast, slow):
    r = multirate(fast, slow, "delay")
    m = np.arange(int(2.0 / slow + 1e-9) + 1)
    y = at(r, "rt.out", m * slow)
    # the input as it was at the previous output hit; x0 at the first
    assert y[0] == -1.0
    np.testing.assert_allclose(y[1:], latest_hit((m[1:] - 1) * slow, fast), atol=1e-12)


def test_rate_transition_is_deterministic_across_solvers():
    a = multirate(0.1, 0.25, "hold")
    b = multirate(0.1, 0.25, "hold", solver="rk4", dt=0.05)
    t_out = np.arange(9) * 0.25
    np.testing.assert_array_equal(at(a, "rt.out", t_out), at(b, "rt.out", t_out))
    # ∫ of the staircase is exact for both: Σ over 0.25 s pieces
    exact = sum(0.25 * latest_hit(k * 0.25, 0.1) for k in range(8))
    assert a["i.out"][-1] == pytest.approx(exact, abs=1e-12)
    assert b["i.out"][-1] == pytest.approx(exact, abs=1e-12)


def test_rate_transition_with_an_offset():
    parts, wires = staircase(0.1)
    parts.update(rt=blocks.RateTransition([0.25, 0.05]))
    r = run(parts, wires + [("src", "rt")], 1.0, solver="rk45")
    t_out = np.arange(4) * 0.25 + 0.05
    np.testing.assert_allclose(at(r, "rt.out", t_out), latest_hit(t_out, 0.1), atol=1e-12)


def test_rate_transition_needs_a_discrete_rate():
    with pytest.raises(ParameterError, match=r"RateTransition: parameter 'sample_time' must be "
                                             r"a discrete period > 0 s"):
        blocks.RateTransition(0.0)
