"""Small diagrams and blocks shared by the engine tests."""

import numpy as np

import blocks
from blocksim import Array, Block, Diagram, Number, Param


class BouncingBall(Block):
    """A ball under gravity: state (height m, velocity m/s); bounces with restitution."""

    h0 = Param(Number(), 1.0, "initial height", unit="m")
    restitution = Param(Number(min=0, max=1), 0.8, "velocity ratio after a bounce")
    g = Param(Number(), 9.81, "gravity", unit="m/s²")

    def setup(self):
        self.add_continuous_state([self.h0, 0.0])
        self.add_output("h", shape=(), feedthrough=False)
        self.add_zero_crossings(1, "falling")

    def outputs(self, t, u, x, d):
        return float(x[0])

    def derivatives(self, t, u, x, d):
        return np.array([x[1], -self.g])

    def zero_crossings(self, t, u, x, d):
        return (x[0],)

    def event(self, t, u, x, d, fired):
        return np.array([0.0, -self.restitution * x[1]]), None


class Counter(Block):
    """Counts its sample hits: a discrete state incremented at every hit."""

    sample_time = Param(Array(), 0.1, "sample time", unit="s")

    def setup(self):
        self.add_discrete_state(0.0)
        self.add_output("count", shape=(), feedthrough=False)
        self.set_sample_time(self.sample_time.tolist())

    def outputs(self, t, u, x, d):
        return d

    def update(self, t, u, x, d):
        return d + 1.0


def first_order_lag_loop():
    """y' = -y + u with u = 1 (a unit step from t = 0)."""
    d = Diagram("lag")
    d.add("u", blocks.Constant(1.0))
    d.add("err", blocks.Sum("+-"))
    d.add("y", blocks.Integrator(0.0))
    d.connect("u", "err.in1")
    d.connect("y", "err.in2")
    d.connect("err", "y")
    return d


def thermostat():
    """Modes: T' = −0.45 T + 2.5 r, r a Relay of T (on at 25, off at 23), T(0) = 0."""
    d = Diagram("thermostat")
    d.add("T", blocks.Integrator(x0=0.0))
    d.add("loss", blocks.Gain(-0.45))
    d.add("relay", blocks.Relay(on_point=25.0, off_point=23.0, on_value=0.0, off_value=5.0))
    d.add("heater", blocks.Gain(2.5))
    d.add("sum", blocks.Sum("++"))
    d.connect("T", "loss", "relay")
    d.connect("relay", "heater")
    d.connect("loss", "sum.in1")
    d.connect("heater", "sum.in2")
    d.connect("sum", "T")
    return d


def solved_loop():
    """x' = y with the algebraic loop y = −x − y (so y = −x/2 and x = e^(−t/2) from x(0) = 1)."""
    d = Diagram("dyn")
    d.add("x", blocks.Integrator(1.0))
    d.add("sum", blocks.Sum("--"))
    d.add("one", blocks.Gain(1.0))
    d.connect("x", "sum.in1")
    d.connect("sum", "one")
    d.connect("one", "sum.in2")
    d.connect("sum", "x")
    return d
