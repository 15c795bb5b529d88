"""The one-block test harness (`blocksim.testing.BlockHarness`): a block's callbacks
called as the engine calls them, checked against the blocks' analytic equations."""

import numpy as np
import pytest
from engine_helpers import BouncingBall, Counter

import blocks
from blocksim import Block, DiagramError, ShapeError, SimulationError
from blocksim.testing import BlockHarness, NotGiven

# (t, u, x, d[, m]) of every call a cache entry's compute received, to count them
COMPUTED = []


class Reads(Block):
    """Declares 'out' without feedthrough but reads its input: the contract's violation."""

    def setup(self):
        self.add_input("in")
        self.add_output("out", feedthrough=False)

    def outputs(self, t, u, x, d):
        return 2.0 * u[0]


class Shared(Block):
    """A cache entry c = u·x shared by the output y = c + 1 and dx/dt = −c."""

    def setup(self):
        self.add_input("u")
        self.add_continuous_state(2.0)
        self.add_output("y", calc=self._y)
        self.add_output("z", calc=self._z)
        self.add_cache("c", self._c, ["y", "z", "derivatives"])

    def _c(self, t, u, x, d):
        COMPUTED.append(t)
        return u[0] * x

    def _y(self, t, u, x, d, c):
        return c + 1.0

    def _z(self, t, u, x, d, c):
        return 3.0 * c

    def derivatives(self, t, u, x, d, c):
        return -c


class Wrong(Block):
    """Declares a scalar output and returns two values."""

    def setup(self):
        self.add_input("in")
        self.add_output("out", shape=())

    def outputs(self, t, u, x, d):
        return np.zeros(2)


class Pair(Block):
    """Two vector inputs of declared shape (3,): sum = a + b."""

    def setup(self):
        self.add_input("a", (3,))
        self.add_input("b", (3,))
        self.add_output("sum", (3,))

    def outputs(self, t, u, x, d):
        return u[0] + u[1]


def test_gain_outputs_its_input_times_the_gain():
    # Gain's output is a Kernel (contract point 11): out = k·in
    h = BlockHarness(blocks.Gain(2.5), {"in": 3.0})
    assert h.outputs() == {"out": 7.5}
    assert h.output("out", u={"in": -4.0}) == -10.0
    assert h.feedthrough == {"out": ("in",)}
    m = BlockHarness(blocks.Gain([[1.0, 2.0], [3.0, 4.0]], multiplication="matrix"),
                     {"in": [1.0, 1.0]})
    np.testing.assert_array_equal(m.output("out"), [3.0, 7.0])   # the matrix's row sums
    assert m.input_shapes == {"in": (2,)} and m.output_shapes == {"out": (2,)}


def decay(t, u, x, d, rate):
    return -rate * x


class Decay(Block):
    """dx/dt = −rate·x with rate 0.5 1/s, out = x: both callbacks are kernels."""

    def setup(self):
        self.add_output("y", feedthrough=False)
        self.add_continuous_state(2.0)
        self.add_kernel("derivatives", decay, 0.5)
        self.add_kernel("outputs", lambda t, u, x, d: x)


def test_callbacks_declared_as_kernels_are_called_as_in_a_run():
    # dx/dt = −0.5·x: −1 at x = 2, 1.5 at x = −3
    h = BlockHarness(Decay())
    assert h.derivatives() == -1.0 and h.derivatives(x=-3.0) == 1.5
    assert h.outputs(x=4.0) == {"y": 4.0}


def test_integrator_outputs_its_state_and_integrates_its_input():
    # y = x (no feedthrough), dx/dt = u; x defaults to x0
    h = BlockHarness(blocks.Integrator(x0=1.5), [3.0])
    assert h.feedthrough == {"out": ()}
    assert h.x0 == 1.5 and h.outputs() == {"out": 1.5}
    assert h.outputs(x=-2.0) == {"out": -2.0}
    assert h.derivatives(u=[-0.25]) == -0.25
    v = BlockHarness(blocks.Integrator(x0=[1.0, 2.0]), {"in": np.zeros(2)})
    np.testing.assert_array_equal(v.derivatives(u={"in": [4.0, 5.0]}), [4.0, 5.0])
    assert isinstance(v.x0, np.ndarray) and v.x0.shape == (2,)


def test_integrator_initial_value_from_its_x0_input():
    # external_x0: the start value is the x0 input, clipped to the limits
    h = BlockHarness(blocks.Integrator(upper=2.0, external_x0=True), {"in": 0.0, "x0": 5.0})
    assert h.initial_conditions() == (2.0, None)
    assert h.initial_conditions(u={"x0": -1.0}) == (-1.0, None)


def test_an_input_an_output_does_not_feed_through_from_is_refused():
    with pytest.raises(DiagramError, match=r"^input 'Reads\.in' is read by an output declared "
                                           r"without feedthrough from it: declare the "
                                           r"feedthrough$"):
        BlockHarness(Reads(), [1.0]).outputs()
    with pytest.raises(DiagramError, match=r"^input 'r\.in' is read"):
        BlockHarness(Reads(), [1.0], name="r").outputs()


def test_saturation_modes_held_and_decided():
    # Saturation to [−1, 1]: modes +1 above, −1 below, 0 within; within a step the held
    # mode's equation holds (mode 0: out = in), a major step's pass decides it first
    h = BlockHarness(blocks.Saturation(upper=1.0, lower=-1.0), {"in": 0.3})
    assert [h.modes(u=[v]) for v in (2.0, -3.0, 0.2)] == [1.0, -1.0, 0.0]
    assert h.outputs(u=[2.0], m=0.0) == {"out": 2.0}
    assert h.outputs(u=[2.0], m=0.0, decide_modes=True) == {"out": 1.0}
    assert h.outputs(u=[0.5], m=-1.0) == {"out": -1.0}
    # zero crossings (in − upper, in − lower)
    np.testing.assert_array_equal(h.zero_crossings(u=[2.0]), [1.0, 3.0])
    # zero crossings off: the modes are decided at every evaluation, none is held
    off = BlockHarness(blocks.Saturation(upper=1.0, lower=-1.0), {"in": 0.3},
                       zero_crossings=False)
    assert off.outputs(u=[2.0], m=0.0) == {"out": 1.0}


def test_a_block_whose_output_reads_no_input_decides_its_modes_from_all_inputs():
    # a limited Integrator at its upper limit 1 rests (mode +1) while the input pushes
    # outward; its output feeds through from nothing, so `modes` sees every input
    h = BlockHarness(blocks.Integrator(x0=0.0, upper=1.0), [0.0])
    assert h.modes(u=[2.0], x=1.0, m=0.0) == 1.0
    assert h.modes(u=[-2.0], x=1.0, m=1.0) == 0.0
    assert h.derivatives(u=[2.0], x=1.0, m=1.0) == 0.0     # resting: dx/dt = 0
    assert h.derivatives(u=[2.0], x=0.5, m=0.0) == 2.0


def test_a_cache_entry_is_computed_once_per_evaluation_and_passed_to_its_users():
    # c = u·x = 3·2 = 6: y = c + 1 = 7, z = 3c = 18, dx/dt = −c = −6
    h = BlockHarness(Shared(), {"u": 3.0})
    COMPUTED.clear()
    assert h.outputs(t=0.5) == {"y": 7.0, "z": 18.0}
    assert COMPUTED == [0.5]                   # one evaluation, one computation
    assert h.derivatives(t=0.75) == -6.0
    assert h.cache("c", x=-1.0) == -3.0
    assert COMPUTED == [0.5, 0.75, 0.0]


def test_update_and_event_return_the_new_states():
    # Counter: d ← d + 1 at each hit; BouncingBall: v ← −e·v at the bounce
    c = BlockHarness(Counter())
    assert c.d0 == 0.0 and c.update() == 1.0 and c.update(d=4.0) == 5.0
    ball = BlockHarness(BouncingBall(restitution=0.5))
    np.testing.assert_array_equal(ball.zero_crossings(x=[0.25, -1.0]), [0.25])
    new_x, new_d = ball.event([True], x=[0.0, -3.0])
    np.testing.assert_array_equal(new_x, [0.0, 1.5])
    assert new_d is None
    assert ball.derivatives(x=[1.0, 2.0]).tolist() == [2.0, -9.81]


def test_an_input_left_out_refuses_to_be_used():
    # an input of a declared shape may be left out: it is NotGiven, refusing any use
    h = BlockHarness(Pair(), {"a": [1.0, 2.0, 3.0]})
    assert h.input_shapes == {"a": (3,), "b": (3,)}
    with pytest.raises(DiagramError, match=r"^input 'Pair\.b' is read but was not given to "
                                           r"the harness: give it a value$"):
        h.outputs()
    np.testing.assert_array_equal(h.output("sum", u={"b": np.ones(3)}), [2.0, 3.0, 4.0])
    assert repr(NotGiven("input 'Pair.b'")) == "<not given input 'Pair.b'>"
    # one without a fixed shape must be given: its value decides the shape
    with pytest.raises(DiagramError, match=r"^BlockHarness: input 'x\.in2' has no fixed shape: "
                                           r"give it a value$"):
        BlockHarness(blocks.Sum("++"), {"in1": 1.0}, name="x")


def test_the_harness_checks_what_it_is_given_and_what_the_block_returns():
    h = BlockHarness(blocks.Gain(2.0), {"in": 1.0})
    with pytest.raises(ShapeError, match=r"^input 'Gain\.in' has shape \(2,\), expected \(\)$"):
        h.outputs(u=[[1.0, 2.0]])
    with pytest.raises(DiagramError, match=r"^Gain: u gives 2 values, the block has 1 inputs "
                                           r"\(in\)$"):
        h.outputs(u=[1.0, 2.0])
    with pytest.raises(DiagramError, match=r"^Gain has no input 'inn'\. Did you mean 'in'\?$"):
        h.outputs(u={"inn": 1.0})
    with pytest.raises(DiagramError, match=r"^Gain declares no modes: m must be None$"):
        h.outputs(m=1.0)
    with pytest.raises(DiagramError, match=r"^Gain declares no continuous state$"):
        h.derivatives()
    # an output of the wrong shape: the engine's check (its checked pass) names it
    with pytest.raises(SimulationError, match=r"^output 'w\.out' \(Wrong\) has shape \(2,\), "
                                              r"expected \(\)$"):
        BlockHarness(Wrong(), [1.0], name="w").outputs()
