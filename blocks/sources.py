"""Sources: blocks without inputs that generate signals (Simulink's Sources library)."""

from __future__ import annotations

import math

import numpy as np

from blocksim import CONSTANT, Array, Block, Number, Param

from ._util import scalar_or_array


class Constant(Block):
    """A constant value, computed once (sample time constant)."""

    value = Param(Array(), 1.0, "the output value", unit="any")

    def setup(self):
        self._value = scalar_or_array(self.value)
        self.add_output("out", shape=self.value.shape, doc="the constant")
        self.set_sample_time(CONSTANT)

    def outputs(self, t, u, x, d):
        return self._value


class Step(Block):
    """A step from `initial` to `final` at `step_time`, located by a zero crossing."""

    step_time = Param(Number(), 1.0, "time of the step", unit="s")
    initial = Param(Array(), 0.0, "output before the step", unit="any")
    final = Param(Array(), 1.0, "output from the step on", unit="any")

    def check(self):
        if self.initial.shape != self.final.shape:
            self.fail("final", f"must have the shape of 'initial' {self.initial.shape}, "
                               f"got {self.final.shape}")

    def setup(self):
        self._initial, self._final = scalar_or_array(self.initial), scalar_or_array(self.final)
        self.add_output("out", shape=self.initial.shape)
        self.add_zero_crossings(1, "rising")

    def outputs(self, t, u, x, d):
        return self._final if t >= self.step_time else self._initial

    def zero_crossings(self, t, u, x, d):
        return (t - self.step_time,)


class Sine(Block):
    """bias + amplitude·sin(frequency·t + phase)."""

    amplitude = Param(Array(), 1.0, "amplitude", unit="any")
    frequency = Param(Array(), 1.0, "angular frequency", unit="rad/s")
    phase = Param(Array(), 0.0, "phase", unit="rad")
    bias = Param(Array(), 0.0, "offset added to the sine", unit="any")

    def check(self):
        try:
            self._shape = np.broadcast_shapes(self.amplitude.shape, self.frequency.shape,
                                              self.phase.shape, self.bias.shape)
        except ValueError:
            self.fail("amplitude", "frequency, phase and bias must broadcast together, got shapes "
                      f"{self.amplitude.shape}, {self.frequency.shape}, {self.phase.shape}, "
                      f"{self.bias.shape}")

    def setup(self):
        self._a, self._w = scalar_or_array(self.amplitude), scalar_or_array(self.frequency)
        self._p, self._b = scalar_or_array(self.phase), scalar_or_array(self.bias)
        self._scalar = self._shape == ()
        self.add_output("out", shape=self._shape)

    def outputs(self, t, u, x, d):
        if self._scalar:
            return self._b + self._a * math.sin(self._w * t + self._p)
        return self._b + self._a * np.sin(self._w * t + self._p)
