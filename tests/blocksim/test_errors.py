"""Every engine error says where and what: tested for its message, not only its type."""

import math

import numpy as np
import pytest

import blocks
from blocksim import (Block, Diagram, DiagramError, Number, Param, ParameterError, ShapeError,
                      SimulationError, simulate)
from engine_helpers import first_order_lag_loop


def test_unknown_block_in_a_connection_names_the_nearest():
    d = first_order_lag_loop()
    d.add("g", blocks.Gain(2.0))
    with pytest.raises(DiagramError) as err:   # refused where the mistake is made
        d.connect("yy", "g")
    assert "connection from unknown block 'yy'. Did you mean 'y'?" in str(err.value)


def test_unknown_port_names_the_valid_ones():
    d = first_order_lag_loop()
    d.add("g", blocks.Gain(2.0))
    with pytest.raises(DiagramError) as err:   # refused where the mistake is made
        d.connect("y.output", "g")
    assert "block 'y' (Integrator) has no output 'output'. Did you mean 'out'?" in str(err.value)


def test_bare_name_of_a_block_with_several_inputs():
    d = first_order_lag_loop()
    d.add("s", blocks.Sum("++"))
    with pytest.raises(DiagramError) as err:   # refused where the mistake is made
        d.connect("y", "s")
    # the loader's message, the same since both use flatten.find_endpoint
    assert "block 's' (Sum) has inputs in1, in2; name the port as 's.<port>'" in str(err.value)


def test_unconnected_input():
    d = Diagram("d")
    d.add("g", blocks.Gain(2.0))
    with pytest.raises(DiagramError) as err:
        d.compile()
    # a Terminator is a sink: the advice names the source that feeds an unused input
    assert str(err.value) == ("unconnected input: 'g.in' (Gain); connect each input to an "
                              "output (a Constant source where no signal is meant)")


def test_input_driven_twice():
    d = first_order_lag_loop()
    d.add("c2", blocks.Constant(2.0))
    d.connect("c2", "err.in1")
    with pytest.raises(DiagramError) as err:
        d.compile()
    assert "input 'err.in1' is driven twice: by 'u.out' and by 'c2.out'" in str(err.value)


def test_duplicate_block_name():
    d = Diagram("d")
    d.add("g", blocks.Gain(2.0))
    with pytest.raises(DiagramError) as err:
        d.add("g", blocks.Gain(3.0))
    assert "duplicate block name 'g'" in str(err.value)


def test_shape_mismatch_names_both_ends_and_shapes():
    d = Diagram("d")
    d.add("v", blocks.Constant([1.0, 2.0, 3.0]))
    d.add("m", blocks.Gain(np.eye(2), multiplication="matrix"))
    d.connect("v", "m")
    with pytest.raises(ShapeError) as err:
        d.compile()
    assert "block 'm' (Gain): matrix gain of shape (2, 2) cannot multiply an input of shape (3,)" \
        in str(err.value)


def test_parameter_errors_name_block_type_and_parameter():
    with pytest.raises(ParameterError) as err:
        blocks.Gain("abc")
    assert "Gain: parameter 'gain' expected a number or an array of numbers, got 'abc'" in str(err.value)
    with pytest.raises(ParameterError) as err:
        blocks.Sum(signs="+*")
    assert "Sum: parameter 'signs' must be a string of '+' and '-', got '+*'" in str(err.value)
    with pytest.raises(ParameterError) as err:
        blocks.Gain(gian=2.0)
    assert "Gain: unknown parameter 'gian'. Did you mean 'gain'?" in str(err.value)
    with pytest.raises(ParameterError) as err:
        blocks.UnitDelay(sample_time=-0.5)
    assert "UnitDelay: parameter 'sample_time' must be > 0 (discrete)" in str(err.value)


class Exploder(Block):
    """Raises ZeroDivisionError once t passes `when`."""

    when = Param(Number(), 0.5, "time of failure", unit="s")

    def setup(self):
        self.add_input("in")
        self.add_output("out")

    def outputs(self, t, u, x, d):
        if t > self.when:
            return 1.0 / (self.when - self.when)
        return u[0]


def test_exception_in_a_block_names_block_time_and_carries_partial_result():
    d = first_order_lag_loop()
    d.add("boom", Exploder(when=0.5))
    d.connect("y", "boom")
    with pytest.raises(SimulationError) as err:
        simulate(d, t_final=1.0, solver="rk4", dt=0.1)
    msg = str(err.value)
    # the input is y = 1 - exp(-0.6) = 0.4511884 (rk4 at 0.1 s: to 3e-7)
    assert "block 'boom' (Exploder) output out failed at t = 0.6 s with input in = 0.45118" in msg
    assert msg.endswith(": ZeroDivisionError: float division by zero")
    assert err.value.block == "boom" and err.value.time == pytest.approx(0.6)
    partial = err.value.result
    assert partial is not None and partial.t[-1] == pytest.approx(0.5)
    assert partial["y.out"][-1] == pytest.approx(1 - math.exp(-0.5), abs=1e-6)


def test_non_finite_derivative_stops_the_run_naming_the_block():
    class Blowup(Block):
        """x' = x² from x0 = 1: finite-time blow-up at t = 1."""

        def setup(self):
            self.add_continuous_state(1.0)
            self.add_output("x", feedthrough=False)

        def outputs(self, t, u, x, d):
            return x

        def derivatives(self, t, u, x, d):
            return x * x

    d = Diagram("blowup")
    d.add("b", Blowup())
    with pytest.raises(SimulationError) as err, np.errstate(over="ignore"):
        simulate(d, t_final=5.0, solver="euler", dt=0.1)   # x_{n+1} = x + h x² overflows
    msg = str(err.value)
    assert "derivative of block 'b' (Blowup) is not finite at t = 2.1 s" in msg
    assert err.value.block == "b"
    assert err.value.result is not None and np.all(np.isfinite(err.value.result["b.x"]))


def test_wrong_output_shape_is_reported_at_initialisation():
    bad = blocks.SFunction(output=lambda t, u, x, d: np.zeros(3), inports=0,
                           outports={"y": 2})
    d = Diagram("bad")
    d.add("s", bad)
    with pytest.raises(SimulationError) as err:
        simulate(d, t_final=1.0)
    assert "output 's.y' (SFunction) has shape (3,), expected (2,)" in str(err.value)


def test_output_reading_an_input_it_does_not_feed_through():
    sneaky = blocks.SFunction(output=lambda t, u, x, d: u[0] * 2.0, feedthrough=False)
    d = first_order_lag_loop()
    d.add("s", sneaky)
    d.connect("y", "s")
    with pytest.raises(SimulationError) as err:
        simulate(d, t_final=1.0)
    assert "input 's.in1' is read by an output declared without feedthrough" in str(err.value)


def test_unknown_solver_names_the_nearest():
    from blocksim import BlocksimError
    with pytest.raises(BlocksimError) as err:
        simulate(first_order_lag_loop(), t_final=1.0, solver="rk455")
    assert "unknown solver 'rk455'. Did you mean 'rk45'?" in str(err.value)


def test_dt_with_a_variable_step_solver_is_refused():
    from blocksim import BlocksimError
    with pytest.raises(BlocksimError) as err:
        simulate(first_order_lag_loop(), t_final=1.0, solver="rk45", dt=0.1)
    assert "dt is for fixed-step solvers; 'rk45' is variable-step" in str(err.value)


def test_interrupted_run_returns_what_it_computed():
    # Ctrl-C arrives as KeyboardInterrupt wherever Python is: here inside a block.
    def output(t, u, x, d):
        if t > 0.35:   # during the step from 0.3 to 0.4: 0.3 is the last complete time
            raise KeyboardInterrupt
        return u[0]
    d = first_order_lag_loop()
    d.add("tap", blocks.SFunction(output=output))
    d.connect("y", "tap")
    with pytest.raises(SimulationError) as err:
        simulate(d, t_final=1.0, solver="rk4", dt=0.1)
    assert str(err.value).startswith("interrupted at t = 0.3 s")
    assert err.value.result.t[-1] == pytest.approx(0.3)
    assert err.value.result["y.out"][-1] == pytest.approx(1 - math.exp(-0.3), abs=1e-5)


def test_step_size_underflow_is_reported_with_time_and_partial_result():
    # x' = x², x(0) = 1 blows up at t = 1 (x = 1/(1 - t)): an error-controlled solver shrinks
    # its step to nothing just before; the failure names the solver and the time
    d = Diagram("blowup")
    d.add("b", blocks.SFunction(derivative=lambda t, u, x, _d: x * x,
                                output=lambda t, u, x, _d: x[0], x0=[1.0], inports=0,
                                feedthrough=False))
    with pytest.raises(SimulationError) as err, np.errstate(over="ignore", invalid="ignore"):
        simulate(d, t_final=2.0, solver="rk45", rtol=1e-8, atol=1e-8, max_step=0.1)
    msg = str(err.value)
    assert msg.startswith("solver 'rk45' failed at t = ")
    assert "Required step size is less than spacing between numbers. If the model is stiff" in msg
    assert abs(err.value.time - 1.0) < 1e-6     # at the blow-up, to the solver's accuracy
    partial = err.value.result
    assert partial is not None and partial.t[-1] > 0.99
    # what it computed on the way is right: x = 1/(1 - t)
    i = np.searchsorted(partial.t, 0.99)
    assert partial["b.out1"][i] == pytest.approx(1 / (1 - partial.t[i]), rel=1e-6)
