"""The Integrator's Simulink options: an external initial/reset value (input x0) and the
state port (output state). Expected values are the integrals of constant inputs by hand."""

import numpy as np
import pytest

import blocks

from stdlib_helpers import away_from, event_times, run

TIGHT = {"solver": "rk45", "rtol": 1e-10, "atol": 1e-12}


def test_external_x0_is_the_start_value():
    """x(0) is the x0 input at t = 0 (3), not parameter x0: out = 3 + 2t from the first row."""
    r = run({"rate": blocks.Constant(2.0), "start": blocks.Constant(3.0),
             "i": blocks.Integrator(external_x0=True)},
            [("rate", "i.in"), ("start", "i.x0")], 2.0, **TIGHT)
    assert r["i.out"][0] == 3.0
    np.testing.assert_allclose(r["i.out"], 3.0 + 2.0 * r.t, rtol=1e-12)


def test_external_x0_vector_start_from_a_scalar_input():
    r = run({"rate": blocks.Constant([1.0, -1.0]), "start": blocks.Constant(0.5),
             "i": blocks.Integrator(x0=[0.0, 0.0], external_x0=True)},
            [("rate", "i.in"), ("start", "i.x0")], 1.0, **TIGHT)
    np.testing.assert_allclose(r["i.out"][-1], [1.5, -0.5], rtol=1e-12)


def test_a_reset_sets_the_x0_inputs_value_at_its_instant():
    """A ramp 10 + t feeds x0; a step at t = 1 resets the integral of 1 to x0(1) = 11
    (1e-12 s after the step's own instant), so out = 11 + (t − 1) afterwards."""
    r = run({"one": blocks.Constant(1.0), "ramp": blocks.Ramp(slope=1.0, start_time=0.0,
                                                             initial_output=10.0),
             "trigger": blocks.Step(step_time=1.0),
             "i": blocks.Integrator(reset="rising", external_x0=True)},
            [("one", "i.in"), ("ramp", "i.x0"), ("trigger", "i.reset")], 2.0, **TIGHT)
    t, y = r.t, r["i.out"]
    keep = away_from(t, [1.0], 1e-9)
    expect = np.where(t < 1.0, 10.0 + t, 11.0 + (t - 1.0))
    np.testing.assert_allclose(y[keep], expect[keep], rtol=1e-10)


def test_state_port_is_the_state_before_a_reset_at_that_instant():
    """Integrating 1 from 0, reset at t = 1 by a rising step to x0 = −2·state: the state
    port reads 1 just before the reset, and the reset sets −2."""
    r = run({"one": blocks.Constant(1.0), "trigger": blocks.Step(step_time=1.0),
             "i": blocks.Integrator(reset="rising", external_x0=True, state_port=True),
             "k": blocks.Gain(-2.0)},
            [("one", "i.in"), ("trigger", "i.reset"), ("i.state", "k"), ("k", "i.x0")],
            1.5, **TIGHT)
    t_reset = event_times(r)[-1]           # the step's own instant, then the reset's
    assert abs(t_reset - 1.0) < 1e-9
    t, state, out = r.t, r["i.state"], r["i.out"]
    rows = np.flatnonzero(t == t_reset)   # recorded before and after the reset's action
    assert abs(state[rows[0]] - 1.0) < 1e-9 and abs(state[rows[-1]] + 2.0) < 1e-9
    np.testing.assert_allclose(out[-1], -2.0 + (1.5 - t_reset), rtol=1e-9)
    np.testing.assert_array_equal(state, out)      # unlimited: the state is the output


def test_state_port_has_no_feedthrough():
    """The reset value computed from the state port forms no algebraic loop (compile would
    refuse one); out and state are both state-only outputs."""
    i = blocks.Integrator(reset="rising", external_x0=True, state_port=True)
    assert i.input_names() == ["in", "reset", "x0"]
    assert [(p.name, p.feedthrough) for p in i.output_ports] == [("out", False), ("state", False)]


@pytest.mark.parametrize("options, inputs, outputs", [
    ({}, ["in"], ["out"]), ({"external_x0": True}, ["in", "x0"], ["out"]),
    ({"state_port": True, "reset": "either"}, ["in", "reset"], ["out", "state"])])
def test_ports_appear_only_when_asked(options, inputs, outputs):
    i = blocks.Integrator(**options)
    assert (i.input_names(), i.output_names()) == (inputs, outputs)


def test_an_x0_input_of_the_wrong_shape_is_refused_at_compile():
    from blocksim import ShapeError
    with pytest.raises(ShapeError, match=r"'i' \(Integrator\).*input 'x0' of shape \(2,\) does "
                                         r"not broadcast to the state's shape \(3,\)"):
        run({"rate": blocks.Constant([1.0, 2.0, 3.0]), "start": blocks.Constant([0.0, 1.0]),
             "i": blocks.Integrator(external_x0=True)},
            [("rate", "i.in"), ("start", "i.x0")], 1.0)


@pytest.mark.parametrize("x0, expects", [([1.0], "(1,)"), ([[0.0, 1.0]], "(1, 2)")])
def test_a_scalar_into_an_x0_with_a_shape_is_refused_at_compile(x0, expects):
    """x0 fixes the state's shape; its derivative is the input, so a scalar input cannot
    drive it (it used to compile and fail at the first derivative)."""
    from blocksim import Diagram, ShapeError
    d = Diagram("d")
    d.add("u", blocks.Constant(1.0))
    d.add("i", blocks.Integrator(x0=x0))
    d.connect("u", "i")
    with pytest.raises(ShapeError) as err:
        d.compile()
    assert str(err.value) == (f"shape mismatch: 'u.out' has shape () but input 'i.in' "
                              f"(Integrator) expects {expects}")


def test_a_matrix_state_resets_to_its_x0_input():
    """A 2×2 state integrating ones, reset at t = 1 to the x0 input [[1, 2], [3, 4]]: at
    t = 1.5 it holds x0 + 0.5 (to the 1e-12-s delay of a reset noticed at a hit)."""
    x0 = np.array([[1.0, 2.0], [3.0, 4.0]])
    r = run({"one": blocks.Constant(np.ones((2, 2))), "trigger": blocks.Step(step_time=1.0),
             "start": blocks.Constant(x0),
             "i": blocks.Integrator(x0=np.zeros((2, 2)), reset="rising", external_x0=True)},
            [("one", "i.in"), ("trigger", "i.reset"), ("start", "i.x0")], 1.5, **TIGHT)
    np.testing.assert_allclose(r["i.out"][0], x0, rtol=0)          # the start value, too
    np.testing.assert_allclose(r["i.out"][-1], x0 + 0.5, rtol=1e-9)
