"""Point 11 of the block contract: a callback computed by a pure function bound to the
block's parameters (`Kernel`, `Block.add_kernel`), one implementation for both modes."""

import numpy as np
import pytest

from blocksim import Block, Diagram, Kernel, ParameterError, simulate
from blocksim.testing import BlockHarness
from blocks import Constant, Gain


def scaled_sum(t, u, x, d, a, b):
    return a * u[0] + b


def decay(t, u, x, d, rate):
    return -rate * x


class Decay(Block):
    """dx/dt = −rate·x, out = x: derivatives and outputs are kernels, no methods."""

    def setup(self):
        self.add_output("y", feedthrough=False)
        self.add_continuous_state(1.0)
        self.add_kernel("derivatives", decay, 0.5)
        self.add_kernel("outputs", lambda t, u, x, d: x)


def test_a_kernel_appends_its_parameters_to_the_call():
    k = Kernel(scaled_sum, 2.0, 1.0)
    assert k(0.0, (3.0,), None, None) == 7.0      # 2·3 + 1
    assert k.params == (2.0, 1.0) and k.function is scaled_sum


def test_the_base_callbacks_call_the_declared_kernels():
    # exact solution of dx/dt = −0.5·x, x(0) = 1: x(2) = e^−1
    r = simulate(_decay_diagram(), t_final=2.0, solver="rk45", rtol=1e-10, atol=1e-12)
    assert r["decay.y"][-1] == pytest.approx(np.exp(-1.0), rel=1e-8)


def _decay_diagram():
    dia = Diagram()
    dia.add("decay", Decay())
    return dia


def test_gain_is_a_kernel_for_both_multiplications():
    assert Gain(gain=3.0).kernels["outputs"](0.0, (2.0,), None, None) == 6.0
    m = Gain(gain=[[1.0, 2.0], [3.0, 4.0]], multiplication="matrix")
    np.testing.assert_array_equal(BlockHarness(m, {"in": [1.0, 1.0]}).output("out"),
                                  [3.0, 7.0])       # row sums of the matrix
    dia = Diagram()
    dia.add("c", Constant(value=2.0))
    dia.add("g", Gain(gain=-1.5))
    dia.connect("c.out", "g.in")
    assert simulate(dia, t_final=0.1)["g.out"][-1] == -3.0


def test_an_unknown_callback_is_refused():
    with pytest.raises(ParameterError, match=r"^Decay: add_kernel: 'output' is not one of "
                                             r"outputs, derivatives, update, zero_crossings, "
                                             r"modes$"):
        Decay().add_kernel("output", decay)


def test_a_kernel_wraps_a_plain_function_only():
    with pytest.raises(TypeError, match="Kernel: expected a plain function"):
        Kernel(3.0)
